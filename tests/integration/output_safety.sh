#!/usr/bin/env bash
# What a careless user does, and what the bed must never do in return:
# delete or overwrite what it did not make, leave half a result, crash or
# hang on a crafted file. Each block reproduces one way it used to go wrong.
#   output_safety.sh TRAILBED WORK_DIR
set -uo pipefail
trailbed="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
# expect CODE TEXT CMD...: the command exits CODE and its stderr holds TEXT.
expect() {
  local code="$1" text="$2"
  shift 2
  "$@" >out.txt 2>err.txt
  local rc=$?
  [[ $rc -eq $code ]] || fail "$*: exit $rc, expected $code: $(cat err.txt)"
  grep -qF -- "$text" err.txt || fail "$*: stderr lacks '$text': $(cat err.txt)"
}
precious() {  # precious DIR: a user's folder with a file in it
  mkdir -p "$1"
  echo "do not delete" >"$1/keep.txt"
}
intact() { [[ "$(cat "$1/keep.txt" 2>/dev/null)" == "do not delete" ]] || fail "$1 was touched"; }

cat >tiny.yaml <<'YAML'
world:
  sections: [{type: field, length_m: 30}]
  trail: {length_m: 30}
camera: {width: 160, height: 120, rate_hz: 10}
tracker: {processing_size: [80, 60], particles: 40}
run: {max_time_s: 20, overlay_every_s: 0}
YAML

# 1. A scenario's name is one folder name, never a path: the suite used to
#    remove_all(out/name).
precious victim
mkdir -p names
for bad in "$work/victim" '""' '../../x' '.' 'a/b'; do
  printf 'include: ../tiny.yaml\nname: %s\n' "$bad" >names/bad.yaml
  expect 2 "name = " "$trailbed" suite names --out suite_names
  expect 2 "name = " "$trailbed" check names/bad.yaml
done
intact victim
[[ ! -e suite_names/summary.json ]] || fail "a suite with a bad name ran"

# 2. --out never replaces a folder or file the bed did not make.
precious user_dir
expect 2 "was not written by trailbed" "$trailbed" render tiny.yaml --at 10 --out user_dir
intact user_dir
expect 2 "was not written by trailbed" "$trailbed" run tiny.yaml --out user_dir
intact user_dir
expect 2 "was not written by trailbed" "$trailbed" suite tiny.yaml --out user_dir
intact user_dir
echo "mine" >user_file
expect 2 "is not a folder" "$trailbed" world tiny.yaml --out user_file
[[ "$(cat user_file)" == mine ]] || fail "world replaced a file"
"$trailbed" world tiny.yaml --out world_out >/dev/null 2>&1 || fail "world"
expect 2 "trailbed world" "$trailbed" render tiny.yaml --at 10 --out world_out  # another command's output
[[ -f world_out/map.png ]] || fail "render replaced world's output"

# 3. A run replaces its own earlier folder whole: nothing stale stays.
"$trailbed" run tiny.yaml --out run_out >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "first run"
[[ -f run_out/report.json ]] || fail "no report"
touch run_out/stale_overlay.png
"$trailbed" run tiny.yaml --out run_out >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "second run"
[[ -f run_out/report.json && ! -e run_out/stale_overlay.png ]] || fail "the rerun mixed old and new files"
[[ -z "$(ls -A . | grep -F '.partial-')" ]] || fail "staging folder left: $(ls -A .)"

# 4. Ctrl-C or kill: exit 130 / 143, the earlier result intact, no staging left.
cp run_out/report.json report_before.json
cat >slow.yaml <<'YAML'
include: tiny.yaml
world:
  sections: [{type: field, length_m: 300}]
  trail: {length_m: 300}
run: {mode: restarts, max_time_s: 400, overlay_every_s: 0.5}
YAML
# until_running PID: waits until the run's staging folder has overlays in it.
until_running() {
  for _ in $(seq 1 300); do
    compgen -G ".*.partial-$1/overlays/*.png" >/dev/null && return 0
    kill -0 "$1" 2>/dev/null || fail "the run ended before it could be interrupted"
    sleep 0.1
  done
  fail "no overlays after 30 s"
}
for sig in INT TERM; do
  "$trailbed" run slow.yaml --out run_out >/dev/null 2>"sig_$sig.txt" &
  pid=$!
  until_running "$pid"
  kill -"$sig" "$pid"
  wait "$pid"
  rc=$?
  want=$([[ $sig == INT ]] && echo 130 || echo 143)
  [[ $rc -eq $want ]] || fail "SIG$sig: exit $rc, expected $want: $(cat "sig_$sig.txt")"
  cmp -s run_out/report.json report_before.json || fail "SIG$sig: the earlier result was changed"
  [[ -z "$(ls -A . | grep -F '.partial-')" ]] || fail "SIG$sig: staging left: $(ls -A .)"
done
"$trailbed" run slow.yaml --out fresh_run >/dev/null 2>&1 &
pid=$!
until_running "$pid"
kill -INT "$pid"
wait "$pid"
[[ ! -e fresh_run ]] || fail "an interrupted first run left a folder"

# 5. Output files: a device is written in place and its errors reported; a
#    link is followed, never replaced.
printf 'not an image' >x.jpg
python3 - <<'PY'
import zlib, struct
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
raw = b"".join(b"\0" + bytes([90, 120, 60] * 64) for _ in range(48))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 64, 48, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
open("photo.png", "wb").write(png)
PY
if [[ -w /dev/full ]]; then
  expect 1 "/dev/full" "$trailbed" find-trail photo.png --json /dev/full
  [[ -c /dev/full ]] || fail "/dev/full is no longer a device"
fi
echo old >target.json
ln -s target.json link.json
"$trailbed" find-trail photo.png --json link.json >/dev/null 2>&1 || fail "find-trail into a link"
[[ -L link.json ]] || fail "the link was replaced by a file"
grep -q '"file"' target.json || fail "the link's target was not written"

# 6. Crafted meshes are bad input, found by check, never a crash.
for index in 2000000000 77777; do
  cat >"mesh_$index.ply" <<PLY
ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
3 0 1 $index
PLY
  printf 'include: tiny.yaml\nworld:\n  props:\n    - {mesh: mesh_%s.ply, s_m: 15, lateral_m: 2}\n' "$index" >"prop_$index.yaml"
  expect 2 "mesh_$index.ply" "$trailbed" check "prop_$index.yaml"
  expect 2 "mesh_$index.ply" "$trailbed" run "prop_$index.yaml" --out "prop_out_$index"
  [[ ! -e "prop_out_$index" ]] || fail "a bad mesh left an output folder"
done

# 7. Values that would hang a run or exhaust memory are refused by check.
printf 'include: tiny.yaml\ntracker: {iterations_per_generation: 1000000000, sequence_iterations: 1000000000}\n' >hang.yaml
expect 2 "tracker.iterations_per_generation" "$trailbed" check hang.yaml

# 8. Silent garbage is an error naming file and line.
: >empty.yaml
expect 2 "empty.yaml: the file holds no keys" "$trailbed" check empty.yaml
printf 'seed: 1\nseed: 2\n' >dup.yaml
expect 2 "dup.yaml:2: key 'seed' is given twice" "$trailbed" check dup.yaml
printf 'seed: 1\n---\nseed: 2\n' >two.yaml
expect 2 "two.yaml:2: a second YAML document" "$trailbed" check two.yaml
printf 'robot:\n  footprint_m: [.inf, .inf]\n' >inf.yaml
expect 2 "inf.yaml:2: key 'robot.footprint_m[0]': value '.inf' is not a finite number" "$trailbed" check inf.yaml
printf 'expect:\n  autonomous_distance_m: {min: .nan}\n' >nan.yaml
expect 2 "nan.yaml:2" "$trailbed" check nan.yaml
printf 'name: caf\xe9\n' >latin1.yaml
expect 2 "latin1.yaml:1: the text is not UTF-8" "$trailbed" check latin1.yaml
printf 'seed: ~\n' >null_seed.yaml
expect 2 "null" "$trailbed" check null_seed.yaml
printf '? [a, b]\n: 1\n' >complex_key.yaml
expect 2 "complex_key.yaml:1" "$trailbed" check complex_key.yaml
python3 -c "print('world: ' + '[' * 5000 + ']' * 5000)" >deep.yaml
expect 2 "deep.yaml" "$trailbed" check deep.yaml
mkdir -p a_folder.yaml
expect 2 "is a folder" "$trailbed" check a_folder.yaml

# 9. A log whose frame is not the size of its calibration is refused by replay.
"$trailbed" run tiny.yaml --record --out rec >/dev/null 2>&1 || [[ $? -eq 3 ]] || fail "run --record"
cp photo.png rec/log/images/000001.png  # 64 x 48, the camera is 160 x 120
cp photo.png rec/log/images/000001_mask.png
expect 2 "its calibration says 160 x 120" "$trailbed" replay rec/log --out replay_out
[[ ! -e replay_out ]] || fail "a refused replay left output"

# 10. Usage errors exit 2, runtime failures 1, missed expectations 3.
expect 2 "" "$trailbed" run --no-such-option
expect 2 "" "$trailbed" suite
printf 'include: tiny.yaml\nexpect:\n  autonomous_distance_m: {min: 10000}\n' >miss.yaml
"$trailbed" run miss.yaml --out miss_out >/dev/null 2>&1
[[ $? -eq 3 ]] || fail "a missed expectation did not exit 3"

echo "output safety: all checks passed"
