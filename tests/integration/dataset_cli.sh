#!/usr/bin/env bash
# `trailbed dataset` at the command line: two worker processes make the
# same files as one; a rerun keeps what is finished; two shards merged by
# `trailbed merge` are the whole set; the progress line is on stderr.
set -euo pipefail
trailbed=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cat >"$work/short.yaml" <<YAML
include: $src/scenarios/regression/summer_mixed.yaml
name: short_mixed
world:
  sections: [{type: mixed, length_m: 50}]
YAML
args=("$work/short.yaml" --vary "$src/scenarios/datasets/varied.yaml" --frames 6 --frames-per-world 2 --size 160x120
      --settle 3)
same() {  # every file of two sets (their manifests aside) byte for byte
  diff -r -x .trailbed-output.json "$1" "$2" >/dev/null || { echo "FAIL: $1 and $2 differ"; diff -rq -x .trailbed-output.json "$1" "$2" | head; exit 1; }
}
"$trailbed" dataset "${args[@]}" -j 2 --out "$work/j2" >"$work/j2.txt" 2>"$work/j2.err"
grep -q "2 processes" "$work/j2.txt" || { echo "FAIL: -j 2 did not use two processes"; cat "$work/j2.txt"; exit 1; }
grep -q "3 of 3 worlds done, 6 frames" "$work/j2.err" || { echo "FAIL: no progress line"; cat "$work/j2.err"; exit 1; }
"$trailbed" dataset "${args[@]}" -j 1 --out "$work/j1" >/dev/null 2>&1
same "$work/j2" "$work/j1"
"$trailbed" dataset "${args[@]}" --out "$work/j1" >"$work/again.txt" 2>/dev/null
grep -q "3 worlds kept" "$work/again.txt" || { echo "FAIL: a rerun made its worlds again"; cat "$work/again.txt"; exit 1; }
"$trailbed" dataset "${args[@]}" --shard 1/2 --out "$work/s1" >/dev/null 2>&1
"$trailbed" dataset "${args[@]}" --shard 2/2 --out "$work/s2" >/dev/null 2>&1
"$trailbed" merge "$work/s1" "$work/s2" --out "$work/merged" >"$work/merge.txt"
grep -q "3 worlds, 6 frames" "$work/merge.txt" || { echo "FAIL: merge"; cat "$work/merge.txt"; exit 1; }
same "$work/j1" "$work/merged"
head -1 "$work/merged/index.csv" | grep -q "^name,world,scenario" || { echo "FAIL: index.csv header"; exit 1; }
[[ $(wc -l <"$work/merged/index.csv") -eq 7 ]] || { echo "FAIL: index.csv rows"; exit 1; }
echo "dataset_cli: ok"
