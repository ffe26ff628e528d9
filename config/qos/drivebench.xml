<?xml version="1.0" encoding="UTF-8" ?>
<!--
  drivebench QoS profiles (Fast DDS 2.9). Every process loads this file and
  picks profiles by name from its config (`qos:` section of the scenario).
  Loop topics: measurements, estimate, inverter_command, load_command,
  reference, plant_truth. State: status (keyed by node). Events: events and
  parameter requests/acks.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- The built-in transports (shared memory and UDPv4), with a deeper
         shared-memory transport: a 4 MB segment and 4096 cells per port
         instead of 512 KB and 512. The composed lockstep loop sends the
         logger about 100 samples per millisecond; with the defaults a burst
         the logger did not take in time overflowed the transport, the
         repairs waited for the 50 ms heartbeat, the writers' keep-all
         histories filled (the plant's write waited in try_remove_change),
         and the logger, once behind, spent 3x the CPU per sample. 60 000
         composed lockstep steps: 6 469-8 003 steps/s in 5 of 6 runs with the
         defaults, 15 906-19 144 in 8 of 8 with both changes (either alone
         was not enough). Five processes and real time measured the same
         (docs/performance.md, "What sets the loop's cost"). tmpfs
         uses a segment's pages only when they are written. -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>drivebench.shm</transport_id>
        <type>SHM</type>
        <segment_size>4194304</segment_size>
        <port_queue_capacity>4096</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>drivebench.udpv4</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <!-- Announcements every 0.5 s instead of Fast DDS's 3 s: a participant
         created beside others (two components started together in one
         drivebench-composite) at times missed the answers to its first
         announcements and heard the others only at their next periodic one,
         3 s later; every such run started 3 s late. -->
    <participant profile_name="drivebench.participant">
      <rtps>
        <name>drivebench</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>drivebench.shm</transport_id>
          <transport_id>drivebench.udpv4</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Shared memory only: every participant of the run must be on this
         host, and nothing on another machine (a monitor, `topic echo`) can
         see them. In real time a writer also sends each sample to a reader on
         the same host over UDP loopback when UDP is there
         (docs/fastdds-findings.md). Without it the composed 10 kHz loop ran
         at 0.97-1.00x real time in 1 s runs (0.55-0.67x with UDP) and 0.83x
         over 60 s; with plant.steady.* as well, 1.00x over 60 s.
         Select it with `qos: {participant: drivebench.shm}`. -->
    <participant profile_name="drivebench.shm">
      <rtps>
        <name>drivebench</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>drivebench.shm</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Lockstep: no step may be lost. Reliable + keep-all: a slow reader
         (the logger) back-pressures the loop instead of losing samples.
         Data-sharing is OFF: a data-sharing reader in another process sends
         the writer an ACKNACK over the transport for every sample it takes
         (StatefulReader::send_ack_if_datasharing in 2.9.1), so each delivery
         cost two wake-ups. Over the shared-memory transport the reader
         acknowledges only when a heartbeat asks. Five-process loop, 2-core VM,
         20 000 steps: 1 473-1 501 -> 2 458-2 483 steps/s, CPU 18.9 -> 11.9 s
         (docs/performance.md, "What sets the loop's cost"). -->
    <data_writer profile_name="lockstep.writer">
      <!-- Keep-all frees a sample only when every reader acknowledged it; the
           default 3 s heartbeat would stall the loop once the history is full
           (4096 samples). 50 ms holds it below about 100 samples at 2 000 steps/s
           and would stall only above 80 000 steps/s. Each heartbeat costs every
           matched reader an ACKNACK and both processes wake-ups: against 5 ms, the
           five-process loop made 20-30 % fewer context switches and ran faster in
           four runs of four (docs/performance.md, "What sets the loop's cost"). On one
           host the shared-memory transport drops a sample only when a port's
           queue overflows, which a lockstep loop (a few samples in flight) does
           not reach; drivebench-udp.xml keeps 5 ms, where it repairs a lost
           datagram. Off data-sharing, 10 / 50 / 200 ms gave the same step rate. -->
      <!-- Nack suppression: a sample sent counts as under way (a NACK for it
           is ignored) for this long. At the default 0 every write armed a
           zero-length timer per matched reader and woke the event thread to
           expire it, about two wake-ups per step in every process. At 10 ms
           the armed timer absorbs the writes in between: CPU of the
           five-process loop 8.7 -> 6.1-6.7 s per 20 000 steps (50 ms: the same);
           a sample lost on one host is repaired 10 ms later at worst. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
        <nackSupressionDuration><sec>0</sec><nanosec>10000000</nanosec></nackSupressionDuration>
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
         keep-last 1. Data-sharing is OFF on every best-effort profile: with
         Fast DDS 2.9.1 a data-sharing reader of a keep-last-1 writer crashed
         (SIGSEGV in DataSharingListener::process_new_data) in about one real-
         time run in six; the shared-memory transport carries them instead. -->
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
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="state.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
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
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="events.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
      </topic>
      <qos>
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
    <!-- The plant topics without a failover lease, for a real-time bench
         with one plant (no standby plant to take over). With a finite lease
         every sample the plant writes restarts its liveliness timer, and
         every reader's, on Fast DDS's event thread: a thread wake-up per
         sample (`perf` on the composed real-time loop: 44 % of the plant's
         thread). Select them with `qos: {plant_writer: plant.steady.writer,
         plant_reader: plant.steady.reader}`; a SIGKILLed plant then keeps
         ownership, so a standby plant never takes over
         (docs/timing.md, "The one-host profiles"). -->
    <data_writer profile_name="plant.steady.writer">
      <qos>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>DURATION_INFINITY</sec></lease_duration>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="plant.steady.reader">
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
