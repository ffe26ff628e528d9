# Deployment manifest: the lockstep bench on two hosts over UDPv4 with a Fast DDS
# discovery server and no multicast. On each host:
#   drivebench launch deploy/two-hosts.yaml --host a      (discovery server, loadgen, plant)
#   drivebench launch deploy/two-hosts.yaml --host b      (logger, estimator, controller)
# or, for a bench host that should start at boot:
#   drivebench deploy systemd deploy/two-hosts.yaml --host a --out /etc/drivebench/two-hosts
# tests/integration/test_multihost.cpp (MultiHost.LaunchPerHostOverUdpEqualsSim) runs
# exactly this file (scenario shortened, domain changed) in two network namespaces
# joined by a veth pair (10.77.0.1 / 10.77.0.2). See docs/deployment.md.
name: two-hosts
scenario: ../config/scenarios/vf-speed-steps.yaml   # its qos: section is replaced by what launch generates
domain: 0                  # DDS domain id of every process (DRIVEBENCH_DOMAIN)
# mode: realtime           # optional: overrides the scenario's timing mode
transport: udpv4           # shm: one host | udpv4: UDP only, data-sharing off | auto: shm within a host, UDP between
discovery:                 # simple (multicast) | server (no multicast discovery at all)
  kind: server
  host: a                  # `launch --host a` starts /usr/bin/fast-discovery-server -i 0 -l 10.77.0.1 -p 11811
  id: 0                    # GUID prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41
  address: 10.77.0.1
  port: 11811
security: false            # DDS Security: {dir, governance} (deploy/secured-bench.yaml); not with a discovery server (Fast DDS 2.9.1, docs/security.md)
ready_timeout: 30          # s; discovery through the server takes about a second, more on a loaded machine
# out: /data/runs/run.h5   # the logger's file (default: run.h5 in launch's --out directory)
# environment: {SPDLOG_LEVEL: info}   # extra variables for every process of the deployment

hosts:
  a:
    address: 10.77.0.1
    components:
      loadgen:
      plant:               # started last on its host: it waits for every peer to be READY
  b:
    address: 10.77.0.2
    components:            # restart: never (default) | on-failure | always, with max_restarts (default 3)
      logger:
      estimator:
      controller:
# A lockstep run ends when the plant has run the scenario: every component
# exits 0 and launch reports the exit codes. In real time a restart policy
# keeps a bench up, e.g. `telemetry: {restart: on-failure, max_restarts: 5}`,
# and a lab's hardware bridge is a component with its own program:
#   bridge: {command: [/opt/lab/bin/inverter-bridge, --port, /dev/ttyUSB0], restart: on-failure}
