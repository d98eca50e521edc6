#!/usr/bin/env bash
# Data set export speed (docs/performance.md): labelled 640x480 frames
# (picture, mask, depth, truth) of varied worlds per second of wall time,
# `trailbed dataset` as a user runs it (one worker process per core, 100
# frames a world). Run by `./bed bench`.
#   bench/bench_dataset.sh TRAILBED SOURCE_DIR WORK_DIR [FRAMES]
set -euo pipefail
trailbed=$1 src=$2 work=$3 frames=${4:-800}
rm -rf "$work"
"$trailbed" dataset "$src/scenarios/regression/summer_forest.yaml" "$src/scenarios/regression/summer_field.yaml" \
  "$src/scenarios/regression/summer_mixed.yaml" "$src/scenarios/regression/leaf_litter.yaml" \
  --vary "$src/scenarios/datasets/varied.yaml" --frames "$frames" --size 640x480 --out "$work" 2>/dev/null |
  sed -n 's/.*made \([0-9]*\) frames in \([0-9.]*\) s (\([0-9.]*\) frames\/s, \([0-9]*\) processes).*/BM_Dataset\/640x480  \1 frames in \2 s: \3 frames\/s (\4 processes)/p'
du -sh "$work" | awk '{print "BM_Dataset/640x480  on disk: " $1}'
rm -rf "$work"
