#!/usr/bin/env bash
# How much of a path tracer's per-sample time is spent inside Embree: the
# figure bench_throughput's throughput_ratio (the integrator's rays/s over raw
# Embree's on the same rays) stands for, measured the same way for Cycles.
#
#   bench/embree_share.sh [BUILD_DIR]     (default build/; needs perf, blender)
#
# Renders bench_throughput's Lambertian scene (bench/blender/throughput_scene.py:
# ground, two spheres, a box; the CIE clear sky with its sun, 1024 x 512;
# 160 x 90, 8 bounces, one thread) with Blender's Cycles, with current Blender's Cycles
# (the bpy module of build.sh's test set-up, when present) and with this
# project's engine, each at LOW and HIGH samples per pixel under perf
# (sampling the CPU at 2999 Hz). In the render thread (the one thread that
# traces rays: the most samples inside Embree), Embree's share of what the extra samples cost is
#   (Embree's samples at HIGH - at LOW) / (all samples at HIGH - at LOW),
# so that start-up, scene building and the world's importance map cancel.
# Prints one line per renderer and `embree_share_<renderer>=X`.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
LOW=16
HIGH=96
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
PATH=/usr/bin:$PATH

for tool in perf blender; do
  command -v "$tool" >/dev/null || { echo "embree_share: $tool is not installed" >&2; exit 2; }
done
[[ -f $BUILD/libsunlit.so ]] || { echo "embree_share: $BUILD/libsunlit.so is not built" >&2; exit 2; }
export SUNLIT_LIBRARY=$BUILD/libsunlit.so SUNLIT_BENCH_CACHE=$WORK

# The render thread's samples, all and inside Embree: "TOTAL EMBREE" for one perf file.
thread_counts() {
  perf script -i "$1" -F tid,ip,dso 2>/dev/null | /usr/bin/python3 -c '
import collections, sys
per_thread = collections.defaultdict(collections.Counter)
for line in sys.stdin:
    fields = line.split()
    if len(fields) >= 2:
        per_thread[fields[0]][fields[-1].strip("()").rsplit("/", 1)[-1]] += 1
def embree(counts):
    return sum(n for dso, n in counts.items() if dso.startswith("libembree"))
render = max(per_thread.values(), key=embree)
print(sum(render.values()), embree(render))
'
}

measure() {  # NAME ENGINE COMMAND... (the command takes SAMPLES OUT.exr ENGINE last)
  local name=$1 engine=$2; shift 2
  local -a counts
  for samples in $LOW $HIGH; do
    perf record -q -F 2999 -o "$WORK/$name.$samples.data" -- "$@" "$samples" \
      "$WORK/$name.$samples.exr" "$engine" >"$WORK/$name.$samples.log" 2>&1 ||
      { echo "embree_share: $name at $samples samples failed:" >&2; tail -5 "$WORK/$name.$samples.log" >&2; exit 1; }
    counts+=($(thread_counts "$WORK/$name.$samples.data"))
  done
  /usr/bin/python3 - "$name" "${counts[@]}" <<'PY'
import sys
name, low_total, low_embree, high_total, high_embree = sys.argv[1], *map(int, sys.argv[2:])
share = (high_embree - low_embree) / (high_total - low_total)
print("%s: render thread %d -> %d samples, Embree %d -> %d" % (name, low_total, high_total,
                                                              low_embree, high_embree))
print("embree_share_%s=%.3f" % (name, share))
PY
}

scene=$ROOT/bench/blender/throughput_scene.py
blender_cmd=(blender -b --factory-startup --python-exit-code 1 -P "$scene" --)
measure "cycles_$(blender --version 2>/dev/null | awk 'NR==1 {print $2}' | tr . _)" CYCLES \
  "${blender_cmd[@]}"
bpy_python=$(ls -d "${XDG_CACHE_HOME:-$HOME/.cache}"/sunlit/bpy-*/bin/python 2>/dev/null | tail -1 || true)
if [[ -n $bpy_python ]]; then
  version=$(basename "$(dirname "$(dirname "$bpy_python")")" | sed 's/bpy-//; s/\./_/g')
  measure "cycles_$version" CYCLES "$bpy_python" "$scene"
fi
measure sunlit SUNLIT "${blender_cmd[@]}"
