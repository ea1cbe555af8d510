#!/bin/sh
# Frame rate of the app during a drag, measured in the app itself.
#
#   benches/app-drag.sh X Y DX DY [STEPS] [SPACING_S] [WINDOW_W WINDOW_H]
#
# Opens $SCENE (default: the default scene) with LIGHTLAB_FRAME_LOG=1, sizes the window (default
# 2150x832: a 1283x720 viewport), presses the mouse at (X, Y) and sweeps it
# back and forth over (X +- DX, Y +- DY): STEPS moves (default 360), SPACING_S
# seconds apart (default 0.008), all sent by ONE xdotool process (a process
# per move sends only about 35 moves a second). Then prints the window's frame
# rate during the drag ("ui" lines of the log) and the frames the renderer
# delivered ("frame" lines) with their render times, the peak memory and the
# page faults (minor: fresh pages of new buffers) during the drag.
#
# Needs a display (e.g. `Xvfb :1 -screen 0 2900x1400x24 & export DISPLAY=:1`),
# xdotool, awk and a release build. Examples, on a 2150x832 window:
#   benches/app-drag.sh 75 358 45 0      # the ks slider of the Material panel
#   benches/app-drag.sh 1100 400 200 60  # orbit the camera
set -eu
X=$1 Y=$2 DX=$3 DY=$4
STEPS=${5:-360} SP=${6:-0.008} WW=${7:-2150} WH=${8:-832}
BIN=${BIN:-./target/release/lightlab}
SCENE=${SCENE:-assets/scenes/default.toml}
LOG=$(mktemp)
LIGHTLAB_FRAME_LOG=1 "$BIN" open "$SCENE" 2>"$LOG" &
APP=$!
WIN=$(xdotool search --sync --name "Light Lab" | head -n 1)
xdotool windowmove "$WIN" 0 0 windowsize "$WIN" "$WW" "$WH"
sleep 3
START=$(wc -l <"$LOG")
FAULTS0=$(awk '{print $10}' /proc/$APP/stat)
# One xdotool command line for the whole drag: a triangle sweep, 120 moves a
# period, at constant speed (4 DX / 120 pixels a move), so that every move
# lands on another pixel and changes what is dragged (a sine sweep repeats
# integer positions near its turning points, and those moves change nothing).
ARGS=$(awk -v x="$X" -v y="$Y" -v dx="$DX" -v dy="$DY" -v n="$STEPS" -v sp="$SP" 'BEGIN {
  printf "mousemove %d %d mousedown 1", x, y
  for (i = 1; i <= n; i++) {
    p = (i % 120) / 120; f = p < 0.25 ? 4 * p : (p < 0.75 ? 2 - 4 * p : 4 * p - 4)
    printf " sleep %s mousemove %d %d", sp, x + dx * f + 0.5, y + dy * f + 0.5 }
  printf " mouseup 1" }')
# shellcheck disable=SC2086
xdotool $ARGS
sleep 0.5
echo "peak memory: $(grep VmHWM /proc/$APP/status | awk '{print $2 / 1024 " MB"}')"
echo "page faults during the drag: $(($(awk '{print $10}' /proc/$APP/stat) - FAULTS0))"
kill "$APP"
tail -n +"$((START + 1))" "$LOG" | awk '
  /^ui / { t[nu++] = $2; cpu[nc++] = $6 }
  /^frame / { f[nf++] = $2; ms[nm++] = $(NF - 1); size = $4; sizes[$4]++ }
  function med(a, n,   i, j, v, b) { for (i = 0; i < n; i++) b[i] = a[i]
    for (i = 1; i < n; i++) { v = b[i]; for (j = i - 1; j >= 0 && b[j] > v; j--) b[j + 1] = b[j]; b[j + 1] = v }
    return n ? b[int(n / 2)] : 0 }
  END {
    if (nu > 1) printf "window: %d frames, %.1f a second; CPU per frame (median) %.1f ms\n", nu, (nu - 1) / (t[nu - 1] - t[0]), med(cpu, nc)
    if (nf > 1) printf "renderer: %d frames delivered, %.1f a second; render time (median) %.1f ms; last size %s\n", nf, (nf - 1) / (f[nf - 1] - f[0]), med(ms, nm), size
    printf "resolutions:"; for (s in sizes) printf " %s x%d", s, sizes[s]; printf "\n"
  }'
rm -f "$LOG"
