#!/usr/bin/env bash
# Screenshots of Sunlit's Render, World (sun panel) and Material panels for
# docs/addon.md, taken by Debian's Blender with a window on a virtual X
# display (Xvfb; `apt-get install xvfb xauth`), Mesa's software OpenGL.
#
#   bench/blender/screenshots.sh [OUT_FOLDER]     (default docs/img)
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$(pwd)
OUT=${1:-$ROOT/docs/img}
command -v xvfb-run >/dev/null || { echo "screenshots.sh: needs xvfb-run (apt-get install xvfb xauth)" >&2; exit 1; }
[[ -e "$ROOT/build/libsunlit.so" ]] || ./build.sh
# Blender shows its splash screen over the window unless it opens a file:
# give it an empty one.
START=$(mktemp -d)
trap 'rm -rf "$START"' EXIT
blender -b --factory-startup --python-expr \
  "import bpy; bpy.ops.wm.save_as_mainfile(filepath='$START/start.blend')" >/dev/null
SUNLIT_ROOT="$ROOT" SUNLIT_LIBRARY="$ROOT/build/libsunlit.so" LIBGL_ALWAYS_SOFTWARE=1 \
  xvfb-run -a -s "-screen 0 1100x1000x24" \
  blender --factory-startup --python-exit-code 1 "$START/start.blend" \
  -P "$ROOT/bench/blender/screenshots.py" -- --out "$OUT"
