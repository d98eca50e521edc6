#!/usr/bin/env bash
# The layer rules (cmake/TrailLayers.cmake) hold for the source tree, and
# reject a planted forbidden include (ours and a third party's) and a
# planted forbidden link, naming both ends.
#   test_layers.sh SOURCE_DIR WORK_DIR CMAKE
set -uo pipefail
src="$1" work="$2" cmake="$3"
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$cmake" -DTRAIL_SOURCE_DIR="$src" -P "$src/cmake/TrailLayers.cmake" > "$work/clean.log" 2>&1 \
  || { cat "$work/clean.log"; fail "the source tree breaks its own layer rules"; }

# A copy of the sources (code and CMake only).
tree="$work/tree"
(cd "$src" && find . \( -name 'build*' -o -name .git -o -name 'trailbed-out' \) -prune -o \
   \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.in' -o -name '*.cmake' \) -print) |
  while read -r f; do mkdir -p "$tree/$(dirname "$f")" && cp "$src/$f" "$tree/$f"; done

plant() {  # plant FILE LINE, expect a failure naming FILE and WHAT
  local file="$1" line="$2" what="$3"
  cp "$tree/$file" "$tree/$file.orig"
  printf '%s\n' "$line" >> "$tree/$file"
  if "$cmake" -DTRAIL_SOURCE_DIR="$tree" -P "$tree/cmake/TrailLayers.cmake" > "$work/planted.log" 2>&1; then
    fail "planting '$line' in $file was not rejected"
  fi
  grep -q "$file" "$work/planted.log" || { cat "$work/planted.log"; fail "the message does not name $file"; }
  grep -q "$what" "$work/planted.log" || { cat "$work/planted.log"; fail "the message does not name $what"; }
  mv "$tree/$file.orig" "$tree/$file"
}
# The batch runners never render, and the tracker never uses the simulator.
plant sim/batch/src/suite.cpp '#include "trail/render/renderer.hpp"' "trail/render/renderer.hpp (layer render)"
plant tracker/src/arc_tracker.cpp '#include "trail/worlds/world.hpp"' "trail/worlds/world.hpp (layer worlds)"
plant robot/src/rigs.cpp '#include "trail/specs/scenario.hpp"' "robot may use only"
# Physics never renders; the batch runners never link Bullet's headers in.
plant sim/physics/src/robot.cpp '#include <GL/osmesa.h>' "GL/osmesa.h"
plant sim/batch/src/sweep.cpp '#include <btBulletDynamicsCommon.h>' "btBulletDynamicsCommon.h"

# Links: a small project with the layers' targets, one of them linking a
# layer it may not use.
mkdir -p "$work/links"
cat > "$work/links/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.22)
project(layers_links NONE)
include("$src/cmake/TrailLayers.cmake")
add_library(trail_render INTERFACE)
add_library(trail_report INTERFACE)
add_library(trail_batch INTERFACE)
target_link_libraries(trail_batch INTERFACE trail_report \${PLANTED})
trail_check_layer_links()
CMAKE
"$cmake" -S "$work/links" -B "$work/links/ok" > "$work/links_ok.log" 2>&1 \
  || { cat "$work/links_ok.log"; fail "allowed links were rejected"; }
if "$cmake" -S "$work/links" -B "$work/links/bad" -DPLANTED=trail_render > "$work/links_bad.log" 2>&1; then
  fail "trail_batch linking trail_render was not rejected"
fi
grep -q "trail_batch (layer batch) links trail_render (layer render)" "$work/links_bad.log" \
  || { cat "$work/links_bad.log"; fail "the link message does not name both ends"; }
if "$cmake" -S "$work/links" -B "$work/links/bad2" -DPLANTED=PkgConfig::OSMESA > "$work/links_bad2.log" 2>&1; then
  fail "trail_batch linking OSMesa was not rejected"
fi
echo "layer rules: the tree passes; 5 planted includes and 2 planted links are rejected"
