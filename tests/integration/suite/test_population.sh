#!/usr/bin/env bash
# Populations of worlds as a user meets them, on small real runs: a suite
# over 10 worlds writes its population figures and a baseline; a build
# that differs in an invisible way (the speed 0.75 -> 0.7501 m/s, which
# moves single runs chaotically) is called "same" against it, a planted
# regression (the camera pitched 8 degrees down, set with --set) "worse"
# with exit 4, and compare --power says how many worlds find it; a bad --set is refused before anything runs;
# shards merge to the same populations; a bad baseline is refused before
# anything runs.
#   test_population.sh TRAILBED WORK_DIR
set -euo pipefail
trailbed="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

cat >"$work/tiny.yaml" <<'YAML'
world:
  sections: [{type: field, length_m: 60}]
  trail: {length_m: 60}
camera: {width: 160, height: 120, rate_hz: 10}
tracker: {processing_size: [80, 60], particles: 60}
run: {max_time_s: 90, overlay_every_s: 0, mode: restarts}
population: {pass_fraction: 0.7}
expect:
  autonomous_distance_m: {min: 20}
YAML
printf 'include: tiny.yaml\nname: tiny\nplanner: {speed_mps: 0.7501}\n' >"$work/null.yaml"

# 1. A population and its baseline.
"$trailbed" suite "$work/tiny.yaml" --worlds 10 -j 2 --out "$work/base" --rebase "$work/baseline" >"$work/base.log" 2>&1 ||
  { cat "$work/base.log"; fail "the base suite failed"; }
cat "$work/base.log"
python3 - "$work" <<'PY' || fail "the population figures are not as documented"
import json, sys
work = sys.argv[1]
s = json.load(open(f"{work}/base/summary.json"))
assert s["totals"]["runs"] == 10 and s["totals"]["scenarios"] == 1, s["totals"]
p = s["populations"][0]
assert p["name"] == "tiny" and p["worlds"] == 10, p["name"]
assert [w["seed"] for w in p["per_world"]] == list(range(1, 11)), "seeds are first_seed (the scenario's seed) + k"
for key in ["interventions_per_km", "unaided_fraction", "median_overlap", "median_abs_lateral_m"]:
    i = p[key]
    assert i["lo"] is not None and i["lo"] <= i["estimate"] <= i["hi"], (key, i)
assert p["first_failure_m"]["survival"], "no survival curve"
# Every world is its own scenario file, an include with its seed.
assert len({c["world_seed"] for c in s["cases"]}) == 10
b = json.load(open(f"{work}/baseline/baseline.json"))
assert b["provenance"]["populations"]["tiny"] == {"worlds": 10, "first_seed": 1}, b["provenance"]
assert "build_digest" in b["provenance"] and "created_utc" in b["provenance"]
assert "wall_time_s" not in json.dumps(b), "a baseline holds only what the runs determine"
PY
grep -q '<testcase name="tiny"' "$work/base/junit.xml" || fail "junit.xml has no testcase for the population"
grep -q '<h2>Populations</h2>' "$work/base/summary.html" || fail "summary.html has no population section"
grep -q '<svg' "$work/base/summary.html" || fail "summary.html has no survival curve"

# 2. The invisible change against the baseline: the same.
set +e
"$trailbed" suite "$work/null.yaml" --worlds 10 -j 2 --out "$work/null" --against "$work/baseline" >"$work/null.log" 2>&1
rc=$?
set -e
cat "$work/null.log"
[[ $rc -ne 4 ]] || fail "an invisible change was called a regression"
python3 -c "import json,sys; v=json.load(open(sys.argv[1]))['verdict']; sys.exit(v!='same')" "$work/null/compare.json" ||
  fail "the invisible change is not 'same'"
[[ -f "$work/null/compare.html" ]] || fail "no compare.html"

# 3. The planted regression, a configuration set on the command line:
# worse, exit 4, from both commands.
set +e
"$trailbed" suite "$work/tiny.yaml" --worlds 10 -j 2 --set camera.pitch_deg=8 --out "$work/pitch" \
  --against "$work/baseline" >"$work/pitch.log" 2>&1
rc=$?
set -e
cat "$work/pitch.log"
[[ $rc -eq 4 ]] || fail "the pitched camera's suite exited $rc against the baseline, expected 4"
grep -q "pitch_deg: 8" "$work/pitch/worlds/tiny.w1.yaml" || fail "--set did not reach the world's scenario"
set +e
"$trailbed" compare "$work/base" "$work/pitch" --json "$work/cmp.json" --html "$work/cmp.html" >"$work/cmp.log" 2>&1
rc=$?
set -e
[[ $rc -eq 4 ]] || { cat "$work/cmp.log"; fail "compare exited $rc, expected 4"; }
python3 - "$work/cmp.json" <<'PY' || fail "compare.json does not carry the verdict and its evidence"
import json, sys
c = json.load(open(sys.argv[1]))
assert c["verdict"] == "worse", c["verdict"]
s = c["scenarios"][0]
assert s["verdict"] == "worse" and s["worlds_paired"] == 10
worse = [m for m in s["metrics"] if m["verdict"] == "worse"]
assert worse and all(m["p_adjusted"] < 0.05 for m in worse), worse
PY
# How many of the 10 worlds it takes: the full size is the comparison
# itself; sizes beyond the paired worlds are refused, exit 2, no file.
set +e
"$trailbed" compare "$work/base" "$work/pitch" --power 3,6,10 --draws 50 --json "$work/power.json" >"$work/power.log" 2>&1
rc=$?
set -e
[[ $rc -eq 4 ]] || { cat "$work/power.log"; fail "compare --power exited $rc, expected 4"; }
python3 - "$work/power.json" <<'PY' || fail "compare --power's detection rates are not as documented"
import json, sys
d = json.load(open(sys.argv[1]))["detection_by_population"]
assert [r["worlds"] for r in d] == [3, 6, 10], d
assert d[0]["worse"] == 0, "3 worlds cannot pass Holm's step over 5 tests"
assert d[2]["draws"] == 1 and d[2]["worse"] == 1, d[2]
assert d[0]["worse"] <= d[1]["worse"] <= d[2]["worse"], d
PY
set +e
"$trailbed" compare "$work/base" "$work/pitch" --power 11 --json "$work/power11.json" >"$work/power11.log" 2>&1
rc=$?
set -e
[[ $rc -eq 2 ]] || { cat "$work/power11.log"; fail "compare --power 11 of 10 worlds exited $rc, expected 2"; }
grep -q "power 11" "$work/power11.log" || fail "the error does not name --power"
[[ ! -e "$work/power11.json" ]] || fail "a refused compare wrote its JSON"
"$trailbed" compare "$work/baseline" "$work/base" >"$work/self.log" || fail "the baseline against its own suite is not 'same'"
grep -q "verdict: same" "$work/self.log" || fail "the baseline against its own suite is not 'same'"

# 4. Shards of the population merge to the same figures.
"$trailbed" suite "$work/tiny.yaml" --worlds 10 -j 2 --shard 1/2 --out "$work/s1" >/dev/null 2>&1 || true
"$trailbed" suite "$work/tiny.yaml" --worlds 10 -j 2 --shard 2/2 --out "$work/s2" >/dev/null 2>&1 || true
"$trailbed" merge "$work/s1" "$work/s2" --out "$work/merged" >/dev/null
python3 - "$work" <<'PY' || fail "merged shards differ from the local population"
import json, sys
work = sys.argv[1]
a = json.load(open(f"{work}/base/summary.json"))["populations"]
b = json.load(open(f"{work}/merged/summary.json"))["populations"]
for p in a + b:
    p.pop("file")
assert a == b
PY

# 5. A baseline that is not one is refused before any run, exit 2.
mkdir -p "$work/not_a_baseline"
set +e
"$trailbed" suite "$work/tiny.yaml" --worlds 10 --out "$work/refused" --against "$work/not_a_baseline" >"$work/bad.log" 2>&1
rc=$?
set -e
[[ $rc -eq 2 ]] || fail "a bad --against exited $rc, expected 2"
grep -q "not_a_baseline" "$work/bad.log" || fail "the error does not name the folder"
[[ ! -e "$work/refused" ]] || fail "a refused suite left an output folder"
# 6. A bad --set (an invalid value, a key the suite owns, no '=') is
# refused before any run, exit 2, naming the key.
for bad in "tracker.particles=-3" "world.seed=4" "camera.pitch_deg"; do
  set +e
  "$trailbed" suite "$work/tiny.yaml" --worlds 2 --set "$bad" --out "$work/refused_set" >"$work/bad_set.log" 2>&1
  rc=$?
  set -e
  [[ $rc -eq 2 ]] || { cat "$work/bad_set.log"; fail "--set $bad exited $rc, expected 2"; }
  grep -q "${bad%%=*}" "$work/bad_set.log" || { cat "$work/bad_set.log"; fail "the error for --set $bad does not name the key"; }
  [[ ! -e "$work/refused_set" ]] || fail "a refused --set left an output folder"
done
echo "population tests passed"
