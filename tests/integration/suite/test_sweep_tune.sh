#!/usr/bin/env bash
# `trailbed sweep`, its shards through GNU parallel and `trailbed merge`,
# and `trailbed tune`, on tiny real runs:
# - a sweep of the time limit: the distance driven grows with it, every
#   point has every seed, the plots and the report exist;
# - the same sweep as two shards run by GNU parallel, merged, gives the
#   same sweep.json as the local run;
# - tuning the planner's speed for distance in a fixed time does not end
#   worse than its start, and the tuned scenario it writes reproduces the
#   best value when run again;
# - held-out worlds confirm a real gain and refuse an idle key's "best".
#   test_sweep_tune.sh TRAILBED WORK_DIR
set -euo pipefail
trailbed="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

cat >"$work/tiny.yaml" <<'YAML'
name: tiny
seed: 1
world:
  sections: [{type: field, length_m: 30}]
  trail: {length_m: 30}
camera: {width: 160, height: 120, rate_hz: 10}
tracker: {processing_size: [80, 60], particles: 60}
run: {max_time_s: 20, overlay_every_s: 0}
YAML
cat >"$work/time.yaml" <<'YAML'
scenario: tiny.yaml
metric: autonomous_distance_m
seeds: [1, 2]
parameters:
  - {key: run.max_time_s, values: [3, 6, 12]}
YAML

# 1. A local sweep.
"$trailbed" sweep "$work/time.yaml" -j 2 --out "$work/local" >"$work/local.log" 2>&1 || { cat "$work/local.log"; fail "sweep"; }
for f in sweep.json sweep.html summary.json junit.xml plot_run.max_time_s.png plot_run.max_time_s.svg; do
  [[ -s "$work/local/$f" ]] || fail "the sweep wrote no $f"
done
grep -q 'plot_run.max_time_s.png' "$work/local/sweep.html" || fail "sweep.html does not show the plot"
grep -q '<svg' "$work/local/plot_run.max_time_s.svg" || fail "the SVG plot is not an SVG"
means=($(grep '"mean"' "$work/local/sweep.json" | sed 's/.*: //; s/,$//'))
[[ ${#means[@]} -eq 3 ]] || fail "expected 3 points with a mean, got ${#means[@]}"
awk -v a="${means[0]}" -v b="${means[1]}" -v c="${means[2]}" 'BEGIN { exit !(a < b && b < c) }' ||
  fail "distance does not grow with the time limit: ${means[*]}"
[[ $(grep -c '"1": ' "$work/local/sweep.json") -eq 3 && $(grep -c '"2": ' "$work/local/sweep.json") -eq 3 ]] ||
  fail "not every point has both seeds"

# --worlds N: N seeds from the file's first in place of its list.
sed 's/values: \[3, 6, 12\]/values: [3]/' "$work/time.yaml" >"$work/one_point.yaml"
"$trailbed" sweep "$work/one_point.yaml" --worlds 3 -j 2 --out "$work/worlds3" >/dev/null 2>&1 || fail "sweep --worlds 3"
python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['points']; sys.exit(sorted(p[0]['by_seed']) != ['1','2','3'])" \
  "$work/worlds3/sweep.json" || fail "sweep --worlds 3 did not run seeds 1-3"

# 2. Two shards through GNU parallel, merged.
parallel --will-cite --halt now,fail=1 "$trailbed" sweep "$work/time.yaml" --shard {}/2 --out "$work/shard{}" ::: 1 2 \
  >"$work/parallel.log" 2>&1 || { cat "$work/parallel.log"; fail "the sweep's shards under GNU parallel"; }
"$trailbed" merge "$work/shard1" "$work/shard2" --out "$work/merged" >/dev/null
cmp "$work/local/sweep.json" "$work/merged/sweep.json" || fail "sharded + merged sweep differs from the local one"

# 3. Tuning: speed for distance in 8 s.
cat >"$work/speed.yaml" <<'YAML'
scenarios: [tiny.yaml]
seeds: [1]
objective: autonomous_distance_m
algorithm: cobyla
max_evaluations: 5
overrides: {run: {max_time_s: 8}}
parameters:
  - {key: planner.speed_mps, start: 0.4, min: 0.3, max: 1.0}
YAML
"$trailbed" tune "$work/speed.yaml" -j 2 --out "$work/tune" >"$work/tune.log" 2>&1 || { cat "$work/tune.log"; fail "tune"; }
cat "$work/tune.log"
value() { grep "\"$1\"" "$2" | head -1 | sed 's/.*: //; s/,$//'; }
start=$(value start_value "$work/tune/tune.json")
best=$(value best_value "$work/tune/tune.json")
awk -v s="$start" -v b="$best" 'BEGIN { exit !(b >= s) }' || fail "tuned value $best is worse than the start $start"
awk -v s="$start" -v b="$best" 'BEGIN { exit !(b > s) }' || fail "tuning a faster speed did not drive farther ($start -> $best)"
[[ -s "$work/tune/convergence.png" && -s "$work/tune/tune.html" ]] || fail "no convergence plot or report"
tuned="$work/tune/tuned/tiny_tuned.yaml"
[[ -s "$tuned" ]] || fail "no tuned scenario"
"$trailbed" run "$tuned" --out "$work/rerun" >/dev/null 2>&1 || fail "the tuned scenario does not run"
again=$(value autonomous_distance_m "$work/rerun/report.json")
awk -v a="$again" -v b="$best" 'BEGIN { exit !(a == b) }' || fail "the tuned scenario gives $again, not the best $best"

# 4. Held-out worlds: a faster speed drives farther in 8 s on worlds the
# tuning never saw (confirmed, tuned scenario written); a key that changes
# nothing is not better there (reported, no tuned scenario).
cat >"$work/held.yaml" <<'YAML'
name: held
scenarios: [tiny.yaml]
seeds: [1]
holdout_seeds: [2, 3, 4, 5, 6, 7]
objective: autonomous_distance_m
algorithm: cobyla
max_evaluations: 3
overrides: {run: {max_time_s: 8}}
parameters:
  - {key: planner.speed_mps, start: 0.4, min: 0.3, max: 1.0}
YAML
"$trailbed" tune "$work/held.yaml" -j 2 --out "$work/held" >"$work/held.log" 2>&1 || { cat "$work/held.log"; fail "tune with held-out seeds"; }
grep -q "confirmed, tuned scenarios written" "$work/held.log" || { cat "$work/held.log"; fail "a real gain was not confirmed on held-out worlds"; }
[[ -s "$work/held/tuned/tiny_tuned.yaml" ]] || fail "a confirmed tuning wrote no tuned scenario"
grep -q '"confirmed": true' "$work/held/tune.json" || fail "tune.json does not record the confirmation"
sed 's/planner.speed_mps, start: 0.4, min: 0.3, max: 1.0/run.overlay_every_s, start: 0, min: 0, max: 5/; s/name: held/name: idle/' \
  "$work/held.yaml" >"$work/idle.yaml"
"$trailbed" tune "$work/idle.yaml" -j 2 --out "$work/idle" >"$work/idle.log" 2>&1 || { cat "$work/idle.log"; fail "tune of an idle key"; }
grep -q "not better on held-out worlds" "$work/idle.log" || { cat "$work/idle.log"; fail "an idle key was reported as tuned"; }
[[ ! -e "$work/idle/tuned" ]] || fail "an unconfirmed tuning wrote tuned scenarios"
printf 'scenarios: [tiny.yaml]\nseeds: [1, 2]\nholdout_seeds: [2]\nparameters: [{key: planner.speed_mps, start: 0.4, min: 0.3, max: 1}]\n' \
  >"$work/overlap.yaml"
set +e
"$trailbed" check "$work/overlap.yaml" >"$work/overlap.log" 2>&1
rc=$?
set -e
[[ $rc -eq 2 ]] && grep -q "holdout_seeds" "$work/overlap.log" || fail "a held-out seed that is also a tuning seed was accepted"
echo "sweep and tune: all checks passed"
