#!/bin/bash
# Runs the lockstep loop across two network namespaces ("hosts") joined by a
# veth pair, over UDPv4 with a discovery server: the deployment of
# deploy/two-hosts.yaml on one machine. Needs root (ip netns).
#
#   tools/netns-bench.sh [--bin DIR] [--duration S] [--out DIR] [--domain N]
#
# Host A (10.77.0.1): fast-discovery-server, plant, loadgen.
# Host B (10.77.0.2): estimator, controller, logger.
# Prints the wall time and steps/s of the run; leaves run.h5 and the logs in
# --out. Namespaces, veth and processes are removed on exit, also on failure.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
bindir=$root/build/bin
duration=1.0
out=$(mktemp -d /tmp/drivebench-netns.XXXXXX)
domain=$((100 + $$ % 100))
qos=${DRIVEBENCH_QOS_FILE:-$root/config/qos/drivebench-udp.xml}   # the profiles file (absolute)
while [ $# -gt 0 ]; do
  case $1 in
    --bin) bindir=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    *) echo "usage: $0 [--bin DIR] [--duration S] [--out DIR] [--domain N]" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
nsa=db-a-$$ nsb=db-b-$$ va=dba$$ vb=dbb$$
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  ip netns del "$nsa" 2>/dev/null || true   # deleting a namespace removes its veth end and so the pair
  ip netns del "$nsb" 2>/dev/null || true
}
trap cleanup EXIT

ip netns add "$nsa"
ip netns add "$nsb"
ip link add "$va" type veth peer name "$vb"
ip link set "$va" netns "$nsa"
ip link set "$vb" netns "$nsb"
ip -n "$nsa" addr add 10.77.0.1/24 dev "$va"
ip -n "$nsb" addr add 10.77.0.2/24 dev "$vb"
for ns in "$nsa" "$nsb"; do ip -n "$ns" link set lo up; done
# No IPv6 on the link: its neighbour discovery would be the only multicast on it.
ip netns exec "$nsa" sysctl -qw net.ipv6.conf."$va".disable_ipv6=1
ip netns exec "$nsb" sysctl -qw net.ipv6.conf."$vb".disable_ipv6=1
ip -n "$nsa" link set "$va" up
ip -n "$nsb" link set "$vb" up

# The scenario: the default one, shortened, with absolute paths and the UDP profiles.
scen=$out/two-hosts.yaml
sed -e "s|^duration: 6.0 |duration: $duration |" \
    -e "s|motor: ../motors/|motor: $root/config/motors/|" \
    -e "s|  file: ../qos/drivebench.xml|  file: $qos\n  participant: udp.client|" \
    "$root/config/scenarios/vf-speed-steps.yaml" > "$scen"

ip netns exec "$nsa" /usr/bin/fast-discovery-server -i 0 -l 10.77.0.1 -p 11811 > "$out/discovery-server.log" 2>&1 &
pids+=($!)
env=(env DRIVEBENCH_PEERS=estimator,controller,loadgen,logger DRIVEBENCH_DOMAIN=$domain)
start() {  # start NS NAME [ARGS...]
  local ns=$1 name=$2; shift 2
  ip netns exec "$ns" "${env[@]}" "$bindir/drivebench-$name" --config "$scen" --ready-timeout 30 "$@" > "$out/$name.log" 2>&1 &
  pids+=($!)
}
t0=$(date +%s.%N)
start "$nsb" logger --out "$out/run.h5"
start "$nsb" estimator
start "$nsb" controller
start "$nsa" loadgen
start "$nsa" plant
plant=$!
rc=0
wait "$plant" || rc=$?
t1=$(date +%s.%N)
# The others finish the steps up to the plant's last one and exit on their own.
for p in "${pids[@]:1}"; do
  for _ in $(seq 200); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$p" 2>/dev/null; then echo "pid $p did not exit within 20 s" >&2; rc=1; else wait "$p" || rc=$?; fi
done
steps=$(awk -v d="$duration" 'BEGIN { printf "%d", d / 1.0e-4 + 0.5 }')
awk -v s="$steps" -v a="$t0" -v b="$t1" 'BEGIN { printf "two namespaces over UDP: %d steps in %.2f s wall (incl. discovery) = %.0f steps/s\n", s, b - a, s / (b - a) }'
for x in "$nsa $va" "$nsb $vb"; do
  set -- $x
  st=/sys/class/net/$2/statistics
  ip netns exec "$1" sh -c "echo \"$2 ($1): rx \$(cat $st/rx_packets) packets, \$(cat $st/rx_bytes) bytes, \$(cat $st/multicast) multicast\""
done
echo "recorded: $out/run.h5 (logs beside it)"
exit $rc
