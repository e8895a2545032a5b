#!/bin/sh
# Screenshot of the Rerun viewer showing a .rrd, without a display (a documentation tool, not
# a test): screenshot-rrd.sh RRD PNG [SECONDS]
#
# Needs: Debian's xvfb, mesa-vulkan-drivers (lavapipe), imagemagick, xdotool, and the viewer of
# `pip install rerun-sdk==0.36.3`. The viewer opens a transparent (depth 32) window: with the
# Composite extension the X server redirects it off screen and the root window stays black,
# so Xvfb runs without Composite. OpenGL (llvmpipe) does not work: the viewer needs R32Float
# render targets, which llvmpipe's GL lacks.
set -eu
if [ $# -lt 2 ]; then
    echo "usage: $0 RRD PNG [SECONDS]" >&2
    exit 2
fi
rrd=$1
png=$2
wait=${3:-15}
[ -f "$rrd" ] || { echo "$0: no such file: $rrd" >&2; exit 2; }
viewer=$(python3 -c "import os, rerun_cli; print(os.path.join(os.path.dirname(rerun_cli.__file__), 'rerun'))")
size=${SIZE:-1600x900}
display=:$((90 + $$ % 9))
runtime=$(mktemp -d)
Xvfb "$display" -screen 0 "${size}x24" -extension Composite >/dev/null 2>&1 &
xvfb=$!
viewer_pid=
cleanup() {
    [ -n "$viewer_pid" ] && kill "$viewer_pid" 2>/dev/null || true
    kill "$xvfb" 2>/dev/null || true
    rm -rf "$runtime"
}
trap cleanup EXIT INT TERM
sleep 2
# A port of its own: the default (9876) may be another viewer's.
port=$((20000 + $$ % 20000))
DISPLAY=$display WGPU_BACKEND=vulkan XDG_RUNTIME_DIR=$runtime \
    "$viewer" --port "$port" "$rrd" >"$runtime/viewer.log" 2>&1 &
viewer_pid=$!
sleep "$wait"
kill -0 "$viewer_pid" 2>/dev/null || { cat "$runtime/viewer.log" >&2; exit 1; }
# The pointer off the views, so that no hover tooltip covers them.
DISPLAY=$display xdotool mousemove 1 1 2>/dev/null || true
sleep 1
DISPLAY=$display import -window root "$png"
echo "wrote $png"
