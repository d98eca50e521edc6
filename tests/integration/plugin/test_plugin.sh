#!/usr/bin/env bash
# A robot software plugin as a user meets it: the bed installed as a CMake
# package, examples/cpp_tracker built out of tree against it, run through
# a scenario on a population of worlds (a short regression: most worlds
# driven far on their own) and again (bit-identical traces); then the
# loader's clear errors: a library built for another interface, one that
# is no plugin, a missing one, a bad config (exit 2, nothing written), and
# one that throws mid-run (the error names it, no output folder).
#   test_plugin.sh TRAILBED SOURCE_DIR BUILD_DIR WORK_DIR CMAKE ABI_PLUGIN SYMBOLS_PLUGIN THROWING_PLUGIN
set -euo pipefail
trailbed="$1" src="$2" build="$3" work="$4" cmake="$5" bad_abi="$6" no_symbols="$7" throwing="$8"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. Install, build the example out of tree.
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log" || { cat "$work/install.log"; fail "install"; }
[[ -f "$work/prefix/lib/cmake/trailbed/trailbedConfig.cmake" ]] || fail "no package config installed"
[[ -f "$work/prefix/include/trail/robot/plugin.hpp" ]] || fail "no plugin header installed"
"$cmake" -S "$src/examples/cpp_tracker" -B "$work/mine" -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log"; fail "the example does not configure against the installed package"; }
"$cmake" --build "$work/mine" >"$work/build.log" 2>&1 || { cat "$work/build.log"; fail "the example does not build"; }
plugin="$work/mine/libcolour_follower.so"
[[ -f "$plugin" ]] || fail "no plugin built"

# 2. A short regression on six worlds: at least four drive 60 m of the
# 80 m trail on their own.
cat >"$work/follower.yaml" <<YAML
name: follower
seed: 3
world:
  sections: [{type: field, length_m: 80}]
  trail: {length_m: 80}
camera: {width: 320, height: 240}
robot_software:
  plugin: mine/libcolour_follower.so
  config: {speed_mps: 0.75, lookahead_m: 3.0}
run: {mode: restarts, max_time_s: 200, overlay_every_s: 0}
population: {worlds: 6, pass_fraction: 0.66}
expect:
  longest_segment_m: {min: 60}
YAML
"$trailbed" suite "$work/follower.yaml" -j 2 --out "$work/suite" >"$work/suite.log" 2>&1 ||
  { cat "$work/suite.log"; fail "the plugin's population did not pass"; }
cat "$work/suite.log" | tail -3
# 3. The same world again: the same trace, bit for bit.
"$trailbed" run "$work/suite/worlds/follower.w3.yaml" --out "$work/again" >/dev/null 2>&1 || true
cmp "$work/suite/follower.w3/trace.csv" "$work/again/trace.csv" || fail "a repeat run of the plugin differs"

# 4. Faulty plugins: exit 2 naming the library and what is wrong, nothing written.
expect_bad() {  # NAME PLUGIN TEXT [CONFIG]
  local name="$1" lib="$2" text="$3" config="${4:-{\}}"
  printf 'include: follower.yaml\nname: %s\nrobot_software: {plugin: "%s", config: %s}\npopulation: {worlds: 1}\n' \
    "$name" "$lib" "$config" >"$work/$name.yaml"
  set +e
  "$trailbed" run "$work/$name.yaml" --out "$work/out_$name" >"$work/$name.log" 2>&1
  local rc=$?
  set -e
  [[ $rc -eq 2 ]] || { cat "$work/$name.log"; fail "$name: exit $rc, expected 2"; }
  grep -qF -- "$text" "$work/$name.log" || { cat "$work/$name.log"; fail "$name: the error lacks '$text'"; }
  [[ ! -e "$work/out_$name" ]] || fail "$name: output left behind"
}
expect_bad abi "$bad_abi" "robot_software.plugin: built for another trailbed (interface 2"
expect_bad symbols "$no_symbols" "not a trailbed plugin: no symbol trailbed_plugin_abi"
expect_bad missing "$work/nowhere/libnothing.so" "key 'robot_software.plugin': plugin library"
expect_bad config "$plugin" "could not be made from robot_software.config: speed_mps must be in (0, 3]" "{speed_mps: 9}"
# 5. A plugin that throws in Step: the run fails naming it, no output folder.
printf 'include: follower.yaml\nname: throws\nrobot_software: {plugin: "%s"}\n' "$throwing" >"$work/throws.yaml"
set +e
"$trailbed" run "$work/throws.yaml" --out "$work/out_throws" >"$work/throws.log" 2>&1
rc=$?
set -e
[[ $rc -ne 0 ]] || fail "a throwing plugin's run succeeded"
grep -qF "the robot software plugin threw in Step at t = " "$work/throws.log" || { cat "$work/throws.log"; fail "the error does not name the call"; }
grep -qF "the planted fault after 1 s" "$work/throws.log" || fail "the error does not carry the plugin's message"
grep -qF "$(basename "$throwing")" "$work/throws.log" || fail "the error does not name the library"
[[ ! -e "$work/out_throws" ]] || fail "a throwing plugin's run left output"
echo "plugin tests passed"
