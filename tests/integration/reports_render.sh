#!/usr/bin/env bash
# The reports a person reads, opened in headless Chromium as a browser
# would: a run's report.html (with its video), a suite's summary.html, a
# sweep's sweep.html and a tuning's tune.html. Each must load every image
# and plot (and its video's metadata) with no console error.
#   reports_render.sh TRAILBED WORK_DIR
set -euo pipefail
trailbed="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work/suite"
fail() { echo "FAIL: $*" >&2; exit 1; }
browser="$(command -v chromium || command -v chromium-browser || true)"
[[ -n "$browser" ]] || fail "no chromium (Debian's chromium package; ./bed installs it)"

cat >"$work/tiny.yaml" <<'YAML'
name: tiny
world:
  sections: [{type: field, length_m: 30}]
  trail: {length_m: 30}
camera: {width: 160, height: 120, rate_hz: 10}
tracker: {processing_size: [80, 60], particles: 60}
run: {max_time_s: 12, overlay_every_s: 2, video: true, mode: restarts}
YAML
cp "$work/tiny.yaml" "$work/suite/tiny.yaml"
sed -i 's/^name: tiny/name: tiny_suite/' "$work/suite/tiny.yaml"
cat >"$work/sweep.yaml" <<'YAML'
scenario: tiny.yaml
overrides: {run: {video: false}}
parameters:
  - {key: planner.speed_mps, values: [0.5, 0.8]}
YAML
cat >"$work/tune.yaml" <<'YAML'
scenarios: [tiny.yaml]
algorithm: cobyla
max_evaluations: 2
overrides: {run: {video: false, max_time_s: 6}}
parameters:
  - {key: planner.speed_mps, start: 0.5, min: 0.3, max: 1.0}
YAML
"$trailbed" run "$work/tiny.yaml" --out "$work/run" >/dev/null 2>&1 || fail "run"
"$trailbed" suite "$work/suite" --out "$work/suite_out" >/dev/null 2>&1 || fail "suite"
"$trailbed" sweep "$work/sweep.yaml" -j 2 --out "$work/sweep_out" >/dev/null 2>&1 || fail "sweep"
"$trailbed" tune "$work/tune.yaml" --out "$work/tune_out" >/dev/null 2>&1 || fail "tune"

check() {  # check PAGE MIN_IMAGES
  local page="$1" min="$2" probe="$work/probe_$(basename "$(dirname "$1")").html"
  cat >"$probe" <<HTML
<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe id="page" src="file://$page" width="1400" height="900"></iframe>
<script>
const frame = document.getElementById('page');
frame.onload = () => {
  const doc = frame.contentDocument;
  const images = Array.from(doc.images);
  const videos = Array.from(doc.querySelectorAll('video'));
  const videoState = v => v.readyState >= 1 ? 'ok' : (v.error ? 'error' : 'pending');
  const start = Date.now();
  const done = () => {
    const waiting = images.some(i => !i.complete) || videos.some(v => videoState(v) === 'pending');
    if (waiting && Date.now() - start < 8000) { setTimeout(done, 100); return; }
    const broken = images.filter(i => !i.complete || i.naturalWidth === 0).map(i => i.getAttribute('src'));
    const badVideos = videos.filter(v => videoState(v) === 'error').map(v => v.getAttribute('src'));
    const slowVideos = videos.filter(v => videoState(v) === 'pending').map(v => v.getAttribute('src'));
    document.getElementById('result').textContent = (broken.length || badVideos.length)
        ? 'BROKEN images: ' + broken.join(' ') + ' videos: ' + badVideos.join(' ')
        : slowVideos.length ? 'SLOW videos: ' + slowVideos.join(' ')
        : 'LOADED images=' + images.length + ' videos=' + videos.length;
  };
  videos.forEach(v => v.load());
  done();
};
</script></body></html>
HTML
  local dom="$work/dom_$(basename "$page" .html).txt" log="$work/console_$(basename "$page" .html).txt"
  local result attempt
  # A video still loading when the wait ends (the machine busy with other
  # tests: its decoder runs in real time, the page's clock in virtual time)
  # is tried again; a video that fails to decode fails at once.
  for attempt in 1 2 3; do
    timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --allow-file-access-from-files \
      --autoplay-policy=no-user-gesture-required --enable-logging=stderr --v=0 --virtual-time-budget=15000 \
      --dump-dom "file://$probe" >"$dom" 2>"$log" || fail "chromium could not open $page"
    result="$(grep -o 'LOADED[^<]*\|BROKEN[^<]*\|SLOW[^<]*\|pending' "$dom" | head -1)"
    [[ "$result" == SLOW* ]] || break
    echo "$page: $result (attempt $attempt)" >&2
  done
  echo "$page: $result"
  [[ "$result" == LOADED* ]] || fail "$page: $result"
  local images="${result#LOADED images=}"
  images="${images%% *}"
  (( images >= min )) || fail "$page shows $images images, expected at least $min"
  # Console errors of the page itself (not of the probe, not of Chromium's own start-up).
  if grep 'CONSOLE' "$log" | grep -v "probe_" | grep -q .; then
    grep 'CONSOLE' "$log" | grep -v "probe_" >&2
    fail "$page logged console messages"
  fi
}
check "$work/run/report.html" 3
grep -q '<video' "$work/run/report.html" || fail "the run's report has no video"
check "$work/suite_out/summary.html" 0
check "$work/sweep_out/sweep.html" 1
check "$work/tune_out/tune.html" 1
echo "reports: all render"
