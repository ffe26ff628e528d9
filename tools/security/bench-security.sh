#!/usr/bin/env bash
# bench-security.sh [ROUNDS] [SAMPLES]
#
# The cost of DDS Security on this machine: the raw ping-pong round trip of
# `drivebench bench --ping-pong-only` (two processes, measurements out,
# inverter_command back, as plant and controller identities) for each
# governance -- off, loop-open, loop-sign (AES-GMAC), encrypt-all (AES-GCM) --
# with the real-time (best effort) and lockstep (reliable) loop QoS. The modes
# are interleaved ROUNDS times (default 5) so that a change of machine load
# hits all of them; the table gives the median over the rounds of each
# round's p50 and p99, and the cost per hop (half the round trip) against off.
# Environment: DRIVEBENCH_BUILD_DIR (default build/), DRIVEBENCH_BENCH_DOMAIN (default 110).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BIN="${DRIVEBENCH_BUILD_DIR:-$ROOT/build}/bin/drivebench"
ROUNDS="${1:-5}"
SAMPLES="${2:-3000}"
DOMAIN="${DRIVEBENCH_BENCH_DOMAIN:-110}"
[ -x "$BIN" ] || { echo "bench-security.sh: $BIN not built (tools/drivebench build)" >&2; exit 1; }

WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
"$ROOT/tools/security/make-pki.sh" "$WORK/pki" >/dev/null
MODES="off loop-open loop-sign encrypt-all"
PROFILES="realtime lockstep"

for round in $(seq 1 "$ROUNDS"); do
  for profile in $PROFILES; do
    for mode in $MODES; do
      sec=()
      [ "$mode" = off ] || sec=(--security "$mode" --security-dir "$WORK/pki")
      line="$("$BIN" bench --ping-pong-only --profile "$profile" --samples "$SAMPLES" --domain "$DOMAIN" "${sec[@]}" 2>/dev/null |
        grep 'raw Fast DDS ping-pong' || true)"
      p50="$(sed -n 's/.*RTT p50 \([0-9.]*\) us.*/\1/p' <<<"$line")"
      p99="$(sed -n 's/.*p99 \([0-9.]*\) us.*/\1/p' <<<"$line")"
      [ -n "$p50" ] || { echo "bench-security.sh: round $round $profile $mode: no result" >&2; continue; }
      echo "$profile $mode $p50 $p99" >>"$WORK/results"
      echo "round $round: $profile $mode p50 $p50 us p99 $p99 us" >&2
    done
  done
done

echo "ping-pong RTT, $SAMPLES samples, median of $ROUNDS interleaved rounds, on $(hostname) ($(nproc) cores):"
printf '%-10s %-12s %10s %10s %16s\n' profile governance "p50 [us]" "p99 [us]" "per hop vs off"
for profile in $PROFILES; do
  off=""
  for mode in $MODES; do
    med() { awk -v p="$profile" -v m="$mode" -v c="$1" '$1==p && $2==m {print $c}' "$WORK/results" | sort -g |
      awk '{v[NR]=$1} END {if (NR==0) print "nan"; else if (NR%2) print v[(NR+1)/2]; else print (v[NR/2]+v[NR/2+1])/2}'; }
    p50="$(med 3)"; p99="$(med 4)"
    [ "$mode" = off ] && off="$p50"
    hop="$(awk -v a="$p50" -v b="$off" 'BEGIN {printf "%+.1f us", (a-b)/2}')"
    printf '%-10s %-12s %10s %10s %16s\n' "$profile" "$mode" "$p50" "$p99" "$hop"
  done
done
