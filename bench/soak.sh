#!/usr/bin/env bash
# The soak: one long run, its memory sampled as it goes.
#   soak.sh TRAILBED SCENARIO OUT_DIR
# The scenario is driven in restarts mode to the end of its trail (a
# wrapper beside OUT_DIR includes it). Prints the run's resident memory
# after warm-up (the first fifth of the run's wall time, when the world and
# the renderer are being built) — its lowest, highest and spread — and
# checks that trace.csv holds no NaN or infinity and that report.json is
# complete; the samples stay in OUT_DIR.rss.txt. Exit 1 when memory spread
# by more than 10 % after warm-up or a
# check fails.
set -uo pipefail
trailbed="$1"
scenario="$2"
out="$3"
samples="$out.rss.txt"  # seconds since start, resident kB
: >"$samples"
wrapper="$out.scenario.yaml"
printf 'include: %s\nrun: {mode: restarts, overlay_every_s: 0}\n' "$(realpath "$scenario")" >"$wrapper"
start=$(date +%s)
"$trailbed" run "$wrapper" --out "$out" >"$out.log" 2>&1 &
pid=$!
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null)
  [[ -n "$rss" ]] && echo "$(($(date +%s) - start)) $rss" >>"$samples"
  sleep 1
done
wait "$pid"
rc=$?
wall=$(($(date +%s) - start))
fail=0
[[ $rc -eq 0 || $rc -eq 3 ]] || { echo "soak: the run exited $rc (see $out.log)"; fail=1; }
python3 - "$samples" "$wall" <<'PY' || fail=1
import sys
rows = [tuple(map(int, l.split())) for l in open(sys.argv[1]) if l.strip()]
wall = int(sys.argv[2])
after = [kb for t, kb in rows if t >= wall / 5]
if len(after) < 5:
    print("soak: too few memory samples after warm-up"); sys.exit(1)
lo, hi, peak = min(after), max(after), max(kb for _, kb in rows)
first, last = after[0], after[-1]
growth = 100.0 * (hi - lo) / lo
print(f"soak: {len(rows)} samples over {wall} s; peak RSS {peak / 1024:.0f} MB; after warm-up {lo / 1024:.0f}-{hi / 1024:.0f} MB "
      f"(first {first / 1024:.0f}, last {last / 1024:.0f}): {growth:.1f} % spread")
sys.exit(0 if growth <= 10 else 1)
PY
if grep -qiE '(^|,)(-?nan|-?inf)(,|$)' "$out/trace.csv" 2>/dev/null; then
  echo "soak: trace.csv holds NaN or infinity"; fail=1
fi
python3 - "$out/report.json" <<'PY' || fail=1
import json, sys
r = json.load(open(sys.argv[1]))
need = ["autonomous_distance_m", "total_autonomous_distance_m", "interventions_per_km", "failure_reason", "sim_time_s",
        "real_time_factor", "segments"]
missing = [k for k in need if k not in r]
if missing: print("soak: report.json lacks", missing); sys.exit(1)
print(f"soak: {r['total_autonomous_distance_m']:.0f} m on its own in {len(r['segments'])} segments, "
      f"{r['interventions_per_km']:.1f} interventions per km, {r['sim_time_s']:.0f} s simulated, "
      f"real-time factor {r['real_time_factor']:.1f}, ended by {r['failure_reason']}")
PY
exit $fail
