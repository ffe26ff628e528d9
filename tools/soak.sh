#!/usr/bin/env bash
# Real-time soak of the five-process bench: runs the default scenario
# in real time for a long time (default one hour at 10 kHz), samples the
# resident memory (VmRSS) of every component periodically, and reports the RSS
# growth per component, crashed components and the late-command rate.
# A benchmark script: it takes as long as you ask (its own ctest runs it for seconds).
#
#   tools/soak.sh [--duration S] [--rate-hz F] [--sample S] [--domain N] [--out DIR]
#                 [--scenario FILE] [--command-timeout-steps N]
#
# Writes DIR/rss.csv (t_s,component,pid,rss_kb), DIR/run.h5 (every loop topic
# decimated 1:100, so an hour stays ~100 MB), the component logs and
# DIR/soak.txt (the report, also printed). Exit 0 ("result: OK") when no component
# crashed and the plant completed every step without a trip, as `drivebench run`
# judges it from the run file; 1 ("result: FAIL: ...") otherwise.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN="${DRIVEBENCH_BUILD_DIR:-$ROOT/build}/bin"
DURATION=3600
RATE=10000
SAMPLE=10
DOMAIN=91
OUT=""
SCENARIO="$ROOT/config/scenarios/vf-speed-steps.yaml"
TIMEOUT_STEPS=""

usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; }
while (($#)); do
  case "$1" in
    --duration) DURATION="$2"; shift 2 ;;
    --rate-hz) RATE="$2"; shift 2 ;;
    --sample) SAMPLE="$2"; shift 2 ;;
    --domain) DOMAIN="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --scenario) SCENARIO="$2"; shift 2 ;;
    --command-timeout-steps) TIMEOUT_STEPS="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "soak: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for v in DURATION RATE SAMPLE; do
  [[ "${!v}" =~ ^[0-9]+([.][0-9]+)?$ ]] && awk "BEGIN{exit !(${!v} > 0)}" || { echo "soak: --$(echo "$v" | tr 'A-Z_' 'a-z-'): must be a positive number (got '${!v}')" >&2; exit 2; }
done
[ -x "$BIN/drivebench" ] || { echo "soak: $BIN/drivebench not built (tools/drivebench build)" >&2; exit 2; }
[ -f "$SCENARIO" ] || { echo "soak: --scenario: no such file: $SCENARIO" >&2; exit 2; }
OUT="${OUT:-$ROOT/runs/soak-$(date -u +%Y%m%dT%H%M%SZ)}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

# The scenario with the soak's duration, rate and decimated recording; its
# relative paths made absolute (it is written into OUT).
PERIOD=$(awk "BEGIN{printf \"%.9g\", 1/$RATE}")
SCEN_DIR="$(cd "$(dirname "$SCENARIO")" && pwd)"
python3 - "$SCENARIO" "$SCEN_DIR" "$OUT/soak.yaml" "$DURATION" "$PERIOD" "$TIMEOUT_STEPS" <<'PY'
import os, re, sys
src, base, dst, duration, period, timeout = sys.argv[1:]
text = open(src).read()
text = re.sub(r'(?m)^duration:.*$', 'duration: %s' % duration, text)
text = re.sub(r'(?m)^control_period:.*$', 'control_period: %s' % period, text)
text = re.sub(r'(?m)^mode:.*$', 'mode: realtime', text)
for key in ('motor', 'file', 'vehicle', 'csv'):
    text = re.sub(r'(?m)^(\s*%s:\s*)(\.\./\S+|\./\S+)' % key, lambda m: m.group(1) + os.path.normpath(os.path.join(base, m.group(2))), text)
if timeout:
    if 'command_timeout_steps' in text:
        text = re.sub(r'command_timeout_steps:\s*\d+', 'command_timeout_steps: %s' % timeout, text)
    else:
        text = re.sub(r'(protection:\s*\{)', r'\1command_timeout_steps: %s, ' % timeout, text)
if '\nrecording:' not in text:
    topics = ['measurements', 'plant_truth', 'estimate', 'inverter_command', 'load_command', 'reference']
    text += '\nrecording:\n  decimation: {%s}\n' % ', '.join('%s: 100' % t for t in topics)
open(dst, 'w').write(text)
PY

echo "soak: ${DURATION} s real time at ${RATE} Hz, RSS every ${SAMPLE} s, domain ${DOMAIN}, in ${OUT}"
"$BIN/drivebench" run --scenario "$OUT/soak.yaml" --mode realtime --out "$OUT/run.h5" --domain "$DOMAIN" --report-only \
  --timeout "$(awk "BEGIN{print int($DURATION * 1.5 + 120)}")" > "$OUT/run.out" 2>&1 &
RUN=$!
trap 'kill $RUN 2>/dev/null || true' INT TERM

echo "t_s,component,pid,rss_kb" > "$OUT/rss.csv"
START=$(date +%s.%N)
sample() {
  local t pid comm rss
  t=$(awk "BEGIN{printf \"%.1f\", $(date +%s.%N) - $START}")
  for pid in $(pgrep -P "$RUN" || true); do
    # argv[0]'s basename: /proc/PID/comm is cut at 15 characters.
    comm=$( (tr '\0' '\n' < "/proc/$pid/cmdline") 2>/dev/null | head -1 || true)
    comm=${comm##*/}
    rss=$(awk '/^VmRSS:/{print $2}' "/proc/$pid/status" 2>/dev/null || true)
    # A component that just exited has no /proc entry: skipped (an `a && b` as the last
    # command would make the function fail, and set -e end the soak).
    if [ -n "$comm" ] && [ -n "$rss" ]; then echo "$t,${comm#drivebench-},$pid,$rss" >> "$OUT/rss.csv"; fi
  done
}
while kill -0 "$RUN" 2>/dev/null; do
  sample
  sleep "$SAMPLE"
done
set +e
wait "$RUN"
RC=$?
set -e

python3 - "$OUT" "$RC" "$DURATION" "$RATE" <<'PY' | tee "$OUT/soak.txt"
import csv, re, sys, os
out, rc, duration, rate = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
rows = list(csv.DictReader(open(os.path.join(out, 'rss.csv'))))
by = {}
for r in rows:
    by.setdefault((r['component'], r['pid']), []).append((float(r['t_s']), int(r['rss_kb'])))
print('soak: %.0f s at %.0f Hz (real time), %d RSS samples' % (duration, rate, len(rows)))
print('  %-12s %8s %10s %10s %10s %10s %12s' % ('component', 'pid', 'rss0 [kB]', 'rss [kB]', 'max [kB]', 'growth', 'kB/min'))
for (comp, pid), s in sorted(by.items()):
    # The first samples include start-up (discovery, first allocations): growth counts from
    # the sample after 10 % of the run, or the second sample.
    t_end = s[-1][0]
    base = next((x for x in s if x[0] >= 0.1 * t_end), s[min(1, len(s) - 1)])
    last = s[-1]
    grow = last[1] - base[1]
    mins = (last[0] - base[0]) / 60.0
    print('  %-12s %8s %10d %10d %10d %+9d %12s' % (comp, pid, base[1], last[1], max(x[1] for x in s), grow,
                                                  ('%+.1f' % (grow / mins)) if mins > 0 else '-'))
run_out = open(os.path.join(out, 'run.out')).read()
failed = re.findall(r'run: component (\S+) failed \(([^)]*)\)', run_out)
# The verdict comes from `drivebench run` itself: its summary names a trip read from the
# run file (the plant's trip event, or fault bits in the recorded measurements) and
# it exits 5 (kExitFault) for it; --report-only keeps the criteria out of the exit code.
trip = re.search(r'(?m)^run: (TRIP: .*)$', run_out)
# The plant's final line, field by field: its field list grows over time.
plant_log = open(os.path.join(out, 'plant.log')).read() if os.path.exists(os.path.join(out, 'plant.log')) else ''
final = [l for l in plant_log.splitlines() if l.startswith('plant: steps=')]
fields = dict(re.findall(r'(\w+)=(\S+)', final[-1])) if final else {}
expected = int(round(duration * rate))
steps = int(fields.get('steps', 0))
if final:
    late = int(fields.get('late_commands', 0))
    print('  plant: %d of %d steps, late commands %d (%.2f %%), longest late run %s, faults %s' %
          (steps, expected, late, 100.0 * late / max(steps, 1), fields.get('max_late_run', '?'), fields.get('faults', '?')))
else:
    print('  plant: no final line (crashed or killed)')
print('  trip: %s' % (trip.group(1) if trip else 'none'))
print('  crashes: %s' % (', '.join('%s (%s)' % f for f in failed) if failed else 'none'))
print('  drivebench run exit code %d' % rc)
problems = []
if trip or rc == 5: problems.append('plant tripped' if trip is None else trip.group(1))
if failed: problems.append('crashed: ' + ', '.join(f[0] for f in failed))
if steps != expected: problems.append('plant ran %d of %d steps' % (steps, expected))
if fields.get('faults', '0x0') not in ('0x0', '0'): problems.append('plant fault bits %s at the end' % fields['faults'])
if rc not in (0, 5): problems.append('drivebench run failed (exit %d, see run.out)' % rc)
print('  result: %s' % ('OK' if not problems else 'FAIL: ' + '; '.join(problems)))
sys.exit(0 if not problems else 1)
PY
