#!/usr/bin/env bash
# `trailbed suite` and `trailbed merge` as a user meets them, on tiny real
# runs: a crash and a hang are errors while the others pass or fail on
# their expectations; junit.xml validates against the JUnit schema; -j 1,
# -j 2 and two shards merged give the same results; a suite killed with
# kill -9 resumes without rerunning what had finished; a result whose report
# is gone, or whose prop mesh changed, is run again.
#   test_suite.sh TRAILBED WORK_DIR
set -euo pipefail
trailbed="$1"
work="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$work"
mkdir -p "$work/base" "$work/mixed" "$work/good"
fail() { echo "FAIL: $*" >&2; exit 1; }

cat >"$work/base/tiny.yaml" <<'YAML'
world:
  sections: [{type: field, length_m: 26}]
  trail: {length_m: 26}
camera: {width: 160, height: 120, rate_hz: 10}
tracker: {processing_size: [80, 60], particles: 60}
run: {max_time_s: 40, overlay_every_s: 0}
YAML
scenario() {  # scenario FOLDER NAME SEED EXPECT_MIN
  printf 'include: ../base/tiny.yaml\nseed: %s\nexpect:\n  autonomous_distance_m: {min: %s}\n' "$3" "$4" >"$work/$1/$2.yaml"
}
scenario good passes 1 5
scenario good misses 2 1000
scenario good also_passes 3 5
cp "$work/good/"*.yaml "$work/mixed/"
scenario mixed aborts 4 5
scenario mixed hangs 5 5

# 1. Crash and hang are errors, the others go on. The wall-time limit
# stretches under a sanitizer (./bed sanitize sets TRAIL_TEST_TIME_SCALE),
# where the passing runs take several times longer.
set +e
limit=$((10 * ${TRAIL_TEST_TIME_SCALE:-1}))
REAL_TRAILBED="$trailbed" "$trailbed" suite "$work/mixed" -j 2 --timeout "$limit" --out "$work/o_mixed" \
  --trailbed "$here/fake_trailbed.sh" >"$work/mixed.log" 2>&1
rc=$?
set -e
cat "$work/mixed.log"
[[ $rc -eq 3 ]] || fail "suite with failures exited $rc, expected 3"
summary="$work/o_mixed/summary.json"
grep -q '"passed": 2' "$summary" || fail "expected 2 passed in $summary"
grep -q '"failed": 1' "$summary" || fail "expected 1 failed in $summary"
grep -q '"errors": 2' "$summary" || fail "expected 2 errors in $summary"
junit="$work/o_mixed/junit.xml"
grep -q 'killed by signal 6' "$junit" || fail "the abort is not reported as a signal in $junit"
grep -q 'time limit' "$junit" || fail "the hang is not reported as a time limit in $junit"
grep -q 'expected &gt;= 1000' "$junit" || fail "the missed expectation is not in $junit"
grep -q '<testcase name="passes"' "$junit" || fail "no testcase for 'passes' in $junit"
xmllint --noout --schema "$here/junit.xsd" "$junit" || fail "$junit does not validate against the JUnit schema"
grep -q '<table>' "$work/o_mixed/summary.html" || fail "no table in summary.html"
[[ ! -e "$work/o_mixed/aborts/report.json" ]] || fail "a crashed run left a report behind"

# 2. Determinism: -j 1, -j 2, and shards 1/2 + 2/2 merged.
outcomes() { sed '/^  "wall_time_s": {/,$d' "$1/summary.json"; }
"$trailbed" suite "$work/good" -j 1 --out "$work/o_j1" >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "suite -j 1"
"$trailbed" suite "$work/good" -j 2 --out "$work/o_j2" >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "suite -j 2"
"$trailbed" suite "$work/good" --shard 1/2 --out "$work/o_s1" >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "shard 1/2"
"$trailbed" suite "$work/good" --shard 2/2 --out "$work/o_s2" >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "shard 2/2"
"$trailbed" merge "$work/o_s1" "$work/o_s2" --out "$work/o_merged" >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "merge"
diff <(outcomes "$work/o_j1") <(outcomes "$work/o_j2") || fail "-j 1 and -j 2 differ"
diff <(outcomes "$work/o_j1") <(outcomes "$work/o_merged") || fail "sharded + merged differs from one suite"
for name in passes misses also_passes; do
  cmp "$work/o_j1/$name/trace.csv" "$work/o_j2/$name/trace.csv" || fail "$name's trace differs between -j 1 and -j 2"
  cmp "$work/o_j1/$name/trace.csv" "$work/o_merged/$name/trace.csv" || fail "$name's merged trace differs"
done
grep -q '"scenarios": 3' "$work/o_merged/summary.json" || fail "the merge lost a scenario"

# 3. Resume: kill -9 the suite after its first run has finished.
"$trailbed" suite "$work/good" -j 1 --out "$work/o_resume" >/dev/null 2>&1 &
suite_pid=$!
for _ in $(seq 1 600); do
  [[ -n "$(ls "$work"/o_resume/*/result.json 2>/dev/null)" ]] && break
  sleep 0.1
done
kill -9 "$suite_pid"
wait "$suite_pid" 2>/dev/null || true
finished=("$work"/o_resume/*/result.json)
[[ ${#finished[@]} -ge 1 && -e "${finished[0]}" ]] || fail "no run finished before the kill"
[[ ${#finished[@]} -lt 3 ]] || fail "all runs finished before the kill: nothing to resume"
first="${finished[0]}"
stamp="$(stat -c %y "$first")"
"$trailbed" suite "$work/good" -j 1 --out "$work/o_resume" >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "resumed suite"
[[ "$(stat -c %y "$first")" == "$stamp" ]] || fail "the resumed suite reran $first"
diff <(outcomes "$work/o_j1") <(outcomes "$work/o_resume") || fail "the resumed suite's results differ"
# 4. Resume trusts a result only with its complete report, and reruns a run
#    whose prop mesh changed; an unchanged run is kept.
kept="$(stat -c %y "$work/o_j1/passes/result.json")"
rm "$work/o_j1/misses/report.json"
"$trailbed" suite "$work/good" -j 1 --out "$work/o_j1" >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "suite after a lost report"
[[ -f "$work/o_j1/misses/report.json" ]] || fail "a result whose report was gone was trusted"
[[ "$(stat -c %y "$work/o_j1/passes/result.json")" == "$kept" ]] || fail "an unchanged run was rerun"
mkdir -p "$work/props"
printf 'v 0 0 0\nv 0.4 0 0\nv 0 0.4 0\nv 0 0 0.4\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n' >"$work/props/cairn.obj"
printf 'include: ../base/tiny.yaml\nworld:\n  props:\n    - {mesh: cairn.obj, s_m: 12, lateral_m: 2.5}\n' >"$work/props/with_prop.yaml"
"$trailbed" suite "$work/props" --out "$work/o_props" >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "suite with a prop"
before="$(stat -c %y "$work/o_props/with_prop/result.json")"
echo "v 0 0 0.5" >>"$work/props/cairn.obj"
sleep 1
"$trailbed" suite "$work/props" --out "$work/o_props" >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "suite after a mesh edit"
[[ "$(stat -c %y "$work/o_props/with_prop/result.json")" != "$before" ]] || fail "a run whose mesh changed was not rerun"
echo "suite: all checks passed"
