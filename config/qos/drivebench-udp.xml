<?xml version="1.0" encoding="UTF-8" ?>
<!--
  drivebench QoS profiles for a deployment over several hosts (Fast DDS 2.9).
  See docs/deployment.md and deploy/two-hosts.yaml.

  The same writer/reader profile names as config/qos/drivebench.xml (so a
  scenario only changes `qos.file` and `qos.participant`, and the lockstep /
  real-time switch keeps working), with two differences:
   * the participant profile `udp.client` uses ONLY the UDPv4 transport (no
     shared memory: it does not cross hosts or network namespaces) and finds
     its peers through a discovery server (CLIENT, no multicast discovery);
   * every data_writer / data_reader has data-sharing OFF (it is a same-host
     mechanism over /dev/shm; with it off every sample goes through UDP).
  The discovery server address below is the one of deploy/two-hosts.yaml
  (10.77.0.1:11811, server id 0). On real machines, copy this file and change
  the address: ROS_DISCOVERY_SERVER does not override this server list (Fast
  DDS 2.9 applies it only to SIMPLE-discovery participants; measured).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- Plain UDPv4; no interface whitelist, so the same file serves every
           host (each announces its own unicast addresses). -->
      <transport_descriptor>
        <transport_id>drivebench.udpv4</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="udp.client">
      <rtps>
        <name>drivebench</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>drivebench.udpv4</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- fast-discovery-server -i 0: prefix 44.53.<id>.5f.45.50.52.4f.53.49.4d.41 -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>10.77.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Lockstep: no step may be lost. Reliable + keep-all: a slow reader
         (the logger) back-pressures the loop instead of losing samples. -->
    <data_writer profile_name="lockstep.writer">
      <!-- Keep-all frees a sample only when every reader acknowledged it; the
           default 3 s heartbeat would stall the loop once the history is full. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>5000000</nanosec></heartbeatPeriod>
      </times>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>10</sec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
    </data_writer>
    <data_reader profile_name="lockstep.reader">
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>100000</nanosec></heartbeatResponseDelay>
      </times>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- Real time: the newest sample is the only useful one. Best effort,
         keep-last 1; the deadline is set from the control period by the
         process (it is not known here). -->
    <data_writer profile_name="loop.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
    </data_writer>
    <data_reader profile_name="loop.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
    <!-- The logger in real time: best effort (it must match best-effort
         writers) but deep, so bursts are absorbed; gaps are counted. -->
    <data_reader profile_name="record.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1024</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- Component state: late joiners get the latest status of every node. -->
    <data_writer profile_name="state.writer">
      <!-- At the default 3 s heartbeat, a reader that had taken nothing since
           the last write acknowledged it only when the heartbeat asked: every
           component's final status drain (wait_for_acknowledgments) waited the
           full 3 s, and every run ended 3 s late. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="state.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- Events and parameter requests: reliable, the last 100 kept for late joiners. -->
    <data_writer profile_name="events.writer">
      <!-- 100 ms heartbeat: see state.writer. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="events.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- External monitors: can never slow the loop (best effort, keep-last 1). -->
    <data_reader profile_name="monitor.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
    <!-- Plant swap: overlays for the topics a plant writes
         (measurements, plant_truth). Only ownership, ownership strength and
         liveliness are taken from these; the rest comes from the class profile
         (lockstep.*, loop.*, record.reader, monitor.reader). Every writer and
         every reader of these topics is EXCLUSIVE (the kinds must match), the
         strongest live plant is read, and plant.ownership_strength in the
         scenario overrides the strength below. Liveliness is MANUAL_BY_TOPIC:
         each sample written asserts it (a plant writes every period), and in
         Fast DDS 2.9.1 only this kind hands ownership over when a writer is
         SIGKILLed. Real time: a 0.5 s lease (failover in about 0.5 s).
         Lockstep: an infinite lease, because a lockstep plant may legitimately
         wait for a slow peer for many seconds and there is no failover in a
         bit-for-bit run. A reader's requested lease must not be shorter than a
         writer's offered one, so readers use the same lease as writers. -->
    <data_writer profile_name="plant.writer">
      <qos>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>500000000</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="plant.reader">
      <qos>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>500000000</nanosec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>
    <data_writer profile_name="plant.lockstep.writer">
      <qos>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>DURATION_INFINITY</sec></lease_duration>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="plant.lockstep.reader">
      <qos>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>DURATION_INFINITY</sec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>
  </profiles>
</dds>
