# Deployment manifest: the lockstep bench on two hosts over UDPv4 with a Fast DDS
# discovery server. This is exactly what tests/integration/test_multihost.cpp
# (MultiHost.TwoNamespacesOverUdpEqualSingleHost) and tools/netns-bench.sh set up,
# with the two "hosts" emulated by network namespaces joined by a veth pair.
# See docs/deployment.md for the contract and how to run it on real machines.
#
# No tool reads this file yet (a `drivebench launch MANIFEST` is future work);
# it is the documented description a person or a launcher follows.
name: two-hosts
scenario: ../config/scenarios/vf-speed-steps.yaml   # any scenario; its qos section is overridden below
domain: 0                  # DDS domain id (DRIVEBENCH_DOMAIN on every process); the test picks 100..199
mode: lockstep

transport:
  kind: udpv4              # the only transport: no shared memory (does not cross hosts)
  data_sharing: off        # every data_writer/data_reader profile sets <data_sharing><kind>OFF</kind>
  multicast: none          # discovery through the server, user data unicast
  qos:                     # the scenario's `qos:` section on every host
    file: ../config/qos/drivebench-udp.xml
    participant: udp.client
    # loop_writer/loop_reader/record_reader/state_*/event_*/monitor_reader keep their
    # default names; drivebench-udp.xml defines them all with data-sharing off.

discovery_server:
  host: a
  id: 0                    # GUID prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41 (in drivebench-udp.xml)
  address: 10.77.0.1
  port: 11811              # UDP
  command: /usr/bin/fast-discovery-server -i 0 -l 10.77.0.1 -p 11811

hosts:
  a:
    address: 10.77.0.1/24
    netns: db-a-<pid>      # emulation only; on real machines the host itself
    components: [plant, loadgen]
  b:
    address: 10.77.0.2/24
    netns: db-b-<pid>
    components: [estimator, controller, logger]

link:                      # emulation only: one veth pair, the only path between the hosts
  type: veth
  ends: {a: dba<pid>, b: dbb<pid>}
  ipv6: disabled           # so the link carries no multicast at all (neighbour discovery)

# Every process gets the same environment and arguments:
environment:
  DRIVEBENCH_PEERS: estimator,controller,loadgen,logger   # every non-plant component of the deployment
  DRIVEBENCH_DOMAIN: "0"
arguments: [--config, SCENARIO, --ready-timeout, "30"]    # logger also: --out RUN.h5
start_order: [discovery_server, logger, estimator, controller, loadgen, plant]
# The plant waits until every peer is READY, runs the scenario and publishes
# FINISHED; the others finish up to its last step and exit 0.

# What crosses the link (writer host -> reader host), per control step:
crosses:
  a_to_b: [measurements, plant_truth, load_command, reference, status]
  b_to_a: [inverter_command, status]
  local_a: [measurements -> loadgen, load_command -> plant]
  local_b: [estimate]      # estimator -> controller and logger, both on b
  # local traffic is UDP too (over the host's own addresses): shared memory is off
  # in the participant profile, not only between hosts.
