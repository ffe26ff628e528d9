# Deployment manifest: the five-process lockstep bench on one host with DDS Security on.
# Make the PKI once (CA, a certificate per identity, signed permissions and governances):
#   tools/security/make-pki.sh pki            # from the repository root: ./pki next to deploy/
#   (its CA key goes to ./pki-ca, which the bench never reads: keep it off the bench host)
#   drivebench launch deploy/secured-bench.yaml
# or, for a bench host that should start at boot:
#   drivebench deploy systemd deploy/secured-bench.yaml --host bench --out /etc/drivebench/secured-bench
# launch checks the directory, the CA, the governance and every component's certificate,
# key and signed permissions before it starts anything, and gives each process its own
# identity (DRIVEBENCH_IDENTITY=<component>; DRIVEBENCH_SECURITY_DIR / _GOVERNANCE for all).
# tests/integration/test_secured_launch.cpp (SecuredLaunch.*) runs this file (PKI, domain
# and scenario length changed). See docs/security.md.
name: secured-bench
scenario: ../config/scenarios/vf-speed-steps.yaml
domain: 0
transport: udpv4           # security: no shared memory, whose segments every local user can read (docs/security.md)
security:                  # false: off, even if the scenario turns it on
  dir: ../pki              # OUTDIR of tools/security/make-pki.sh, relative to this file
  governance: loop-open    # loop-open (one host) | loop-sign | encrypt-all (several hosts); docs/security.md
ready_timeout: 60          # s; authentication adds about a second per participant on a loaded machine

hosts:
  bench:
    components:            # each authenticates as its name: <dir>/<name>.cert.pem, .key.pem, .permissions.p7s
      logger:
      estimator:
      controller:
      loadgen:
      plant:
      # a lab's hardware bridge names the identity it authenticates as (its certificate must exist):
      #   bridge: {command: [/opt/lab/bin/inverter-bridge], identity: plant, restart: on-failure}
      # a process that is no DDS participant: identity: none
