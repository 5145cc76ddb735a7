#!/usr/bin/env bash
# bench/run.sh — run one group of benchmarks and print their figures.
#
#   bench/run.sh tracer [--quick]
#
# tracer: builds the library and the benchmarks (Release), then runs
#   bench_throughput    the integrator's rays/s against raw Embree on the same
#                       rays (Lambertian and glossy/tabular scenes)
#   bench_extraction    RMSE at equal wall time, sun extracted or not, on the
#                       CIE clear sky and Blender's forest.exr; plots into
#                       docs/img (RMSE against time; against samples by bounces)
#   bench_render_threads  the same render on 1 and 2 threads
#   embree_share.sh     the share of Cycles' and this engine's per-sample time
#                       spent inside Embree on bench_throughput's scene
#                       (Blender and perf; the yardstick of throughput_ratio)
# and ends with the lines throughput_ratio=X, extraction_rmse_ratio=Y and
# thread_scaling=Z. About 10 minutes on 2 cores (--quick: about 2).
#
#   bench/run.sh textures [--quick]
#
# textures: bench_textures (bench/bench_textures.c): the texture cache's
#   memory against the images' bytes, 2 GB of textures in one scene (not
#   with --quick), and a textured sample's time against the untextured
#   one; ends with texture_memory_ratio=X and texture_time_ratio=Y. About
#   a minute (--quick: 10 s); writes 2 GB of PPM files under out/textures.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build"
OUT="$ROOT/out"
group="${1:-}"
quick="${2:-}"
if [[ ( "$group" != tracer && "$group" != textures ) || ( -n "$quick" && "$quick" != --quick ) ]]; then
  echo "usage: bench/run.sh tracer|textures [--quick]" >&2
  exit 2
fi
if [[ "$group" == textures ]]; then
  "$ROOT/build.sh" deps
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD" -j "$(nproc)" --target bench_textures >/dev/null
  mkdir -p "$OUT/textures"
  big=--big
  [[ -n "$quick" ]] && big=
  echo "== bench_textures"
  /usr/bin/time -f "whole command: %e s wall, peak resident %M KiB" \
    "$BUILD/bench_textures" $quick $big --folder "$OUT/textures" | tee "$OUT/textures.txt"
  exit 0
fi
# Debian's packages (the compiler, Embree, OpenImageIO, matplotlib) first,
# and Debian's interpreter for the plots whatever python3 comes first on PATH.
"$ROOT/build.sh" deps
PYTHON=/usr/bin/python3
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j "$(nproc)" --target bench_throughput bench_extraction \
  bench_render_threads sunlit >/dev/null
mkdir -p "$OUT"

echo "== bench_throughput"
"$BUILD/bench_throughput" $quick | tee "$OUT/tracer_throughput.txt"
echo "== bench_extraction"
"$BUILD/bench_extraction" $quick | tee "$OUT/tracer_extraction.tsv"
"$PYTHON" "$ROOT/bench/plot_tracer.py" "$OUT/tracer_extraction.tsv" "$ROOT/docs/img"
echo "== bench_render_threads"
"$BUILD/bench_render_threads" $quick | tee "$OUT/tracer_threads.txt"
echo "== embree_share"
"$ROOT/bench/embree_share.sh" "$BUILD" | tee "$OUT/tracer_embree_share.txt"

echo "== figures"
grep -h '^throughput_ratio=' "$OUT/tracer_throughput.txt" | tail -1
grep -h '^extraction_rmse_ratio=' "$OUT/tracer_extraction.tsv" | tail -1
grep -h '^thread_scaling=' "$OUT/tracer_threads.txt" | tail -1
