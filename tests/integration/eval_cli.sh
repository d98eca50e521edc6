#!/usr/bin/env bash
# `trailbed eval` over a population at the command line: two worker
# processes give the same table as one, and a world of the population is
# the scenario file a user writes for it (an include with its seeds).
set -euo pipefail
trailbed=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
args=(--length 3 --step 0.25)
file="$src/scenarios/realism/wcc_summer.yaml"
"$trailbed" eval "$file" --worlds 2 -j 2 "${args[@]}" --out "$work/j2" >"$work/j2.txt"
grep -q "2 of 2 worlds evaluated" "$work/j2.txt" || { echo "FAIL: no progress"; cat "$work/j2.txt"; exit 1; }
grep -q "95 % over worlds" "$work/j2.txt" || { echo "FAIL: no interval column"; cat "$work/j2.txt"; exit 1; }
"$trailbed" eval "$file" --worlds 2 -j 1 "${args[@]}" --out "$work/j1" >/dev/null
strip() { grep -v '"wall_time_s"' "$1"; }
diff <(strip "$work/j2/eval.json") <(strip "$work/j1/eval.json") >/dev/null ||
  { echo "FAIL: -j 2 and -j 1 differ"; diff <(strip "$work/j2/eval.json") <(strip "$work/j1/eval.json") | head; exit 1; }
# World 2 of the population (the file's first seed + 1) as its own file.
second=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['worlds'][1]['seed'])" "$work/j1/eval.json")
cat >"$work/second.yaml" <<YAML
include: $file
name: wcc_summer.w$second
seed: $second
world: {seed: $second}
population: {worlds: 1, first_seed: $second}
YAML
"$trailbed" eval "$work/second.yaml" "${args[@]}" --out "$work/second" >/dev/null
python3 - "$work/j1/eval.json" "$work/second/eval.json" <<'PY'
import json, sys
pop, one = (json.load(open(p)) for p in sys.argv[1:3])
world = pop["worlds"][1]
rows = {(r["section"], r["cues"]): r["median_overlap"] for r in world["rows"]}
alone = {(r["section"], r["cues"]): r["median_overlap"] for r in one["rows"]}
assert rows == alone, (rows, alone)
assert one["worlds"][0]["name"] == world["name"], (one["worlds"][0]["name"], world["name"])
# The pooled table's world column is each world's own median.
for r in pop["rows"]:
    assert r["world_median_overlap"][1] == rows[(r["section"], r["cues"])]
    assert r["median_overlap_lo"] <= r["median_overlap"] <= r["median_overlap_hi"]
PY
echo "eval_cli: ok"
