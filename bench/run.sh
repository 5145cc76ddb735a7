#!/usr/bin/env bash
# bench/run.sh — run the benchmarks that the manuals quote, one group at a
# time, and print their figures.
#
#   bench/run.sh --list             every group: its name, the manual section
#                                   that quotes it, and the programs it runs
#   bench/run.sh GROUP [--quick]    one group (--quick: the programs' quick
#                                   modes, where they have one)
#   bench/run.sh native [--quick]   every group that needs no Blender
#   bench/run.sh blender [--quick]  every group that runs inside Blender
#   bench/run.sh all [--quick]      both
#
# Each group builds what it needs (Release, in build/), runs its programs
# once, tees their output into out/bench-GROUP*.txt and prints it. The
# groups that run inside Blender use Debian's Blender (/usr/bin/blender) and,
# where the manual quotes both lanes, the bpy module of `./build.sh test`'s
# set-up as well (SUNLIT_BPY_PYTHON, default the interpreter of
# ${XDG_CACHE_HOME:-~/.cache}/sunlit/bpy-5.0.1; skipped with a line saying so
# when it is absent). Benchmarks time things: on a shared machine run one
# group at a time, and read ratios measured in one run.
#
# The table below is the one place that names the groups: --list prints it,
# and tests/py/test_bench_commands.py checks that every program under bench/
# is reachable from it and that every `bench/run.sh GROUP` the manuals name
# is one of its groups.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build"
OUT="$ROOT/out"
# Debian's interpreter (matplotlib, OpenImageIO's module) whatever python3
# comes first on PATH, and Debian's Blender.
PYTHON=/usr/bin/python3
BLENDER=/usr/bin/blender
BPY_PYTHON="${SUNLIT_BPY_PYTHON:-${XDG_CACHE_HOME:-$HOME/.cache}/sunlit/bpy-5.0.1/bin/python}"

# name | kind (native or blender) | the manual and its sections (headings, or
# their beginnings) that quote the group | what it runs
GROUP_TABLE=(
  "tracer|native|docs/rendering.md: Speed and accuracy; Cost (bench/bench_environment.c|bench_throughput bench_extraction bench/plot_tracer.py bench_render_threads bench/embree_share.sh"
  "sampler|native|docs/rendering.md: Sampler|bench_sampler"
  "environment|native|docs/rendering.md: Cost (bench/bench_environment.c|bench_environment"
  "device|native|docs/rendering.md: Devices and threads|bench_device"
  "material|native|docs/rendering.md: Cost|bench_material"
  "textures|native|docs/rendering.md: Textures and shading programs|bench_textures"
  "scene-scale|native|docs/rendering.md: Memory and time (bench/bench_scene_scale.c)|bench_scene_scale"
  "brdf|native|docs/brdf.md: Resolution study: accuracy against memory and time; Default grids of the built-in bakes|bench_brdf bench/plot_brdf.py bench_brdf_defaults"
  "sky|native|docs/sky.md: Speed and the choice of supersampling|bench_sky"
  "solar|native|docs/solar.md: Accuracy|bench_solar"
  "detect|native|docs/detection.md: Speed and memory; The whole|bench_detect bench/bench_analyze_command.py"
  "correct|native|docs/correction.md: Accuracy and speed; Every map the tests and the demo use; Physical bounds and warnings|bench_correct bench/plot_scene_kinds.py bench/plot_sky_pixels.py bench/blender/bench_interior_command.py"
  "farm-survey|native|docs/farm.md: Measured: survey wall time|bench/farm_survey.py"
  "agreement|blender|docs/addon.md: Agreement: measured|bench/blender/bench_agreement.py"
  "speed|blender|docs/addon.md: Speed: the error at equal wall time|bench/blender/bench_speed.py bench/blender/plot_speed.py"
  "shadow-catcher|blender|docs/addon.md: Shadow catcher: measured|bench/blender/bench_shadow_catcher.py"
  "denoise|blender|docs/addon.md: Denoise: measured|bench/blender/bench_denoise.py"
  "light-paths|blender|docs/addon.md: Render settings|bench/blender/bench_light_paths.py"
  "many-lights|blender|docs/rendering.md: Many lamps: the light tree|bench_many_lights bench/blender/bench_many_lights.py"
  "export|blender|docs/addon.md: Export and its speed|bench/blender/bench_export.py"
  "world-lighting|blender|docs/addon.md: The world's lighting|bench/blender/bench_world_lighting.py"
  "material-build|blender|docs/addon.md: Materials|bench/blender/bench_material_build.py"
  "pictures|blender|docs/addon.md: Pictures|bench/blender/pictures.py"
  "textured-car|blender|docs/addon.md: Node graphs|bench/plot_textured_car.py"
  "demo|blender|docs/addon.md: Demo|./build.sh demo (bench/blender/demo.py)"
  "screenshots|blender|docs/addon.md: Against Cycles|bench/blender/screenshots.sh"
  "farm-task|blender|docs/farm.md: The sun analysis, once per job|bench/blender/farm_task.py"
  "farm-local|blender|docs/farm.md: Measured: tiles against wall time|bench/blender/farm_local.py"
  "farm-slurm|blender|docs/farm.md: Measured: through Slurm|bench/blender/farm_slurm.py"
)

usage() {
  echo "usage: bench/run.sh --list | GROUP [--quick] | native|blender|all [--quick]" >&2
  echo "groups: $(group_names | tr '\n' ' ')" >&2
  exit 2
}

group_names() {
  local row
  for row in "${GROUP_TABLE[@]}"; do echo "${row%%|*}"; done
}

list_groups() {
  local row name kind section runs
  for row in "${GROUP_TABLE[@]}"; do
    IFS='|' read -r name kind section runs <<<"$row"
    printf '%s\t%s\t%s\t%s\n' "$name" "$kind" "$section" "$runs"
  done
}

group_kind() {
  local row name kind rest
  for row in "${GROUP_TABLE[@]}"; do
    IFS='|' read -r name kind rest <<<"$row"
    [[ $name == "$1" ]] && { echo "$kind"; return 0; }
  done
  return 1
}

QUICK=""
BUILT=""
build() {
  # Debian's packages (the compiler, Embree, OpenImageIO, matplotlib) once,
  # then the targets asked for.
  if [[ -z $BUILT ]]; then
    "$ROOT/build.sh" deps
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
    BUILT=1
  fi
  cmake --build "$BUILD" -j "$(nproc)" --target "$@" >/dev/null
  mkdir -p "$OUT"
}

# run NAME COMMAND...: prints a header, runs COMMAND with the library and
# the CLI of build/, tees its standard output into out/bench-NAME.txt (its
# messages on standard error go to the terminal only).
run() {
  local name=$1
  shift
  echo "== $name${QUICK:+ (--quick)}"
  SUNLIT_LIBRARY="$BUILD/libsunlit.so" SUNLIT_CLI="$BUILD/sunlit" SUNLIT_ROOT="$ROOT" \
    "$@" | tee "$OUT/bench-$name.txt"
}

blender_script() {
  # blender_script NAME SCRIPT [ARGS...]: Debian's Blender, headless.
  local name=$1 script=$2
  shift 2
  PATH=/usr/bin:$PATH run "$name" "$BLENDER" -b --factory-startup --python-exit-code 1 \
    -P "$ROOT/$script" -- "$@"
}

bpy_script() {
  # bpy_script NAME SCRIPT [ARGS...]: the bpy module, when it is set up.
  local name=$1 script=$2
  shift 2
  if [[ ! -x $BPY_PYTHON ]]; then
    echo "== $name: SKIPPED: no bpy module at $BPY_PYTHON (./build.sh test sets it up)"
    return 0
  fi
  PATH=/usr/bin:$PATH run "$name" "$BPY_PYTHON" "$ROOT/$script" "$@"
}

group_tracer() {
  build bench_throughput bench_extraction bench_render_threads sunlit
  run tracer-throughput "$BUILD/bench_throughput" $QUICK
  run tracer-extraction "$BUILD/bench_extraction" $QUICK
  cp "$OUT/bench-tracer-extraction.txt" "$OUT/tracer_extraction.tsv"
  # The full run's plots are docs/rendering.md's pictures; --quick's stay in out/.
  local plots="$ROOT/docs/img"
  [[ -n $QUICK ]] && plots="$OUT/bench"
  mkdir -p "$plots"
  "$PYTHON" "$ROOT/bench/plot_tracer.py" "$OUT/tracer_extraction.tsv" "$plots"

  run tracer-threads "$BUILD/bench_render_threads" ${QUICK:+1}
  if command -v perf >/dev/null && [[ -x $BLENDER ]]; then
    run tracer-embree-share "$ROOT/bench/embree_share.sh" "$BUILD"
  else
    echo "== tracer-embree-share: SKIPPED: needs perf and $BLENDER"
  fi
  echo "== tracer figures"
  grep -h '^throughput_ratio=' "$OUT/bench-tracer-throughput.txt" | tail -1
  grep -h '^extraction_rmse_ratio=' "$OUT/bench-tracer-extraction.txt" | tail -1
  grep -h '^thread_scaling=' "$OUT/bench-tracer-threads.txt" | tail -1
}

group_sampler() {
  build bench_sampler
  run sampler "$BUILD/bench_sampler" $QUICK
}

group_environment() {
  build bench_environment
  # --quick: a 2048 x 1024 map instead of the 8192 x 4096 one the manual quotes.
  run environment "$BUILD/bench_environment" ${QUICK:+2048}
}

group_device() {
  build bench_device
  run device "$BUILD/bench_device" ${QUICK:+2}
}

group_material() {
  build bench_material
  run material "$BUILD/bench_material"
}

group_textures() {
  build bench_textures
  mkdir -p "$OUT/textures"
  # Without --quick, 2 GB of textures in one scene (written under out/textures).
  local big=--big
  [[ -n $QUICK ]] && big=
  run textures /usr/bin/time -f "whole command: %e s wall, peak resident %M KiB" \
    "$BUILD/bench_textures" $QUICK $big --folder "$OUT/textures"
}

group_scene_scale() {
  build bench_scene_scale
  run scene-scale "$BUILD/bench_scene_scale"
}

group_brdf() {
  build bench_brdf bench_brdf_defaults
  run brdf "$BUILD/bench_brdf"
  cp "$OUT/bench-brdf.txt" "$OUT/brdf_resolution.tsv"
  "$PYTHON" "$ROOT/bench/plot_brdf.py" "$OUT/brdf_resolution.tsv" "$ROOT/docs/img/brdf_resolution.png"
  run brdf-defaults "$BUILD/bench_brdf_defaults"
}

group_sky() {
  build bench_sky
  run sky "$BUILD/bench_sky" ${QUICK:+1024 1}
}

group_solar() {
  build bench_solar
  run solar "$BUILD/bench_solar"
}

group_detect() {
  build bench_detect sunlit
  mkdir -p "$OUT/detect"
  # --quick: a 2048 x 1024 map instead of the 8192 x 4096 one the manual quotes.
  local width=8192
  [[ -n $QUICK ]] && width=2048
  run detect "$BUILD/bench_detect" "$width" "$OUT/detect"
  run detect-command "$PYTHON" "$ROOT/bench/bench_analyze_command.py" ${QUICK:+--runs 1}
}

group_correct() {
  build bench_correct sunlit
  run correct "$BUILD/bench_correct"
  run correct-scene-kinds "$PYTHON" "$ROOT/bench/plot_scene_kinds.py" "$ROOT/docs/img"
  run correct-sky-pixels "$PYTHON" "$ROOT/bench/plot_sky_pixels.py" \
    "$ROOT/docs/img/sky-pixels-forest-city.png"
  # The whole headless command of an interior render: wall time and peak memory.
  PATH=/usr/bin:$PATH run correct-interior-command /usr/bin/time -o /dev/stdout \
    -f "whole command: %e s wall, %M KiB peak" "$BLENDER" -b --factory-startup \
    --python-exit-code 1 -P "$ROOT/bench/blender/bench_interior_command.py"
}

group_farm_survey() {
  build sunlit
  run farm-survey "$PYTHON" "$ROOT/bench/farm_survey.py" /usr/share/blender/datafiles/studiolights/world \
    ${QUICK:+1}
}

group_agreement() {
  build sunlit
  blender_script agreement-3.4 bench/blender/bench_agreement.py --json "$OUT/agreement-3.4.json" \
    --picture "$ROOT/docs/img/agreement-cie-clear.png"
  bpy_script agreement-bpy bench/blender/bench_agreement.py --json "$OUT/agreement-bpy.json"
}

group_shadow_catcher() {
  build sunlit
  blender_script shadow-catcher-3.4 bench/blender/bench_shadow_catcher.py $QUICK
  bpy_script shadow-catcher-bpy bench/blender/bench_shadow_catcher.py $QUICK
  echo "== shadow-catcher figures"
  grep -h '^time_to_1pct_ratio=' "$OUT"/bench-shadow-catcher-*.txt || true
}

group_light_paths() {
  build sunlit
  bpy_script light-paths-bpy bench/blender/bench_light_paths.py
  echo "== light-paths figures"
  grep -h '^mean_ratio=' "$OUT"/bench-light-paths-*.txt || true
}

group_many_lights() {
  build sunlit bench_many_lights
  run many-lights-native "$BUILD/bench_many_lights" $QUICK
  blender_script many-lights-3.4 bench/blender/bench_many_lights.py $QUICK
  bpy_script many-lights-bpy bench/blender/bench_many_lights.py $QUICK
  echo "== many-lights figures"
  grep -h '_growth=\|_vs_' "$OUT"/bench-many-lights-*.txt || true
}

group_denoise() {
  build sunlit
  # The bpy module's Blender has OpenImageDenoise; Debian's 3.4.1 has none.
  bpy_script denoise bench/blender/bench_denoise.py $QUICK
}

group_speed() {
  build sunlit
  mkdir -p "$OUT/bench"
  local tsv="$OUT/bench/speed${QUICK:+-quick}.tsv"
  # The default run's plot is docs/addon.md's picture; --quick's stays in out/.
  local png="$ROOT/docs/img/speed-cie-clear.png"
  [[ -n $QUICK ]] && png="$OUT/bench/speed-cie-clear-quick.png"
  blender_script speed bench/blender/bench_speed.py $QUICK --tsv "$tsv"
  "$PYTHON" "$ROOT/bench/blender/plot_speed.py" "$tsv" "$png"
}

group_world_lighting() {
  build sunlit
  blender_script world-lighting-3.4 bench/blender/bench_world_lighting.py
  bpy_script world-lighting-bpy bench/blender/bench_world_lighting.py
}

group_material_build() {
  build sunlit
  blender_script material-build-3.4 bench/blender/bench_material_build.py
  bpy_script material-build-bpy bench/blender/bench_material_build.py
}

group_export() {
  build sunlit
  blender_script export-3.4 bench/blender/bench_export.py
  bpy_script export-bpy bench/blender/bench_export.py
}

group_pictures() {
  build sunlit
  # The default run's strips are docs/addon.md's pictures; --quick's stay in out/.
  local folder="$ROOT/docs/img"
  [[ -n $QUICK ]] && folder="$OUT/pictures"
  blender_script pictures bench/blender/pictures.py $QUICK --out "$folder"
}

group_textured_car() {
  build sunlit
  mkdir -p "$OUT/bench"
  SUNLIT_TEXTURED_CAR_OUT="$OUT/bench/car-3.4.npz" \
    blender_script textured-car-3.4 tests/blender/test_textured_render.py
  if [[ -x $BPY_PYTHON ]]; then
    SUNLIT_TEXTURED_CAR_OUT="$OUT/bench/car-5.0.npz" \
      bpy_script textured-car-bpy tests/blender/test_textured_render.py
    "$PYTHON" "$ROOT/bench/plot_textured_car.py" "$OUT/bench/car-3.4.npz" "$OUT/bench/car-5.0.npz" \
      "$ROOT/docs/img/textured-car.png"
  fi
}

group_demo() {
  run demo /usr/bin/time -f "whole ./build.sh demo: %e s wall" "$ROOT/build.sh" demo
}

group_screenshots() {
  build sunlit
  run screenshots "$ROOT/bench/blender/screenshots.sh" "$ROOT/docs/img"
}

group_farm_task() {
  build sunlit
  blender_script farm-task bench/blender/farm_task.py ${QUICK:+3}
}

group_farm_local() {
  build sunlit
  blender_script farm-local bench/blender/farm_local.py
}

group_farm_slurm() {
  build sunlit
  blender_script farm-slurm bench/blender/farm_slurm.py
}

run_group() {
  local fn="group_${1//-/_}"
  "$fn"
}

case "${1:-}" in
  --list)
    [[ $# -eq 1 ]] || usage
    list_groups
    exit 0 ;;
  "") usage ;;
esac
target=$1
if [[ $# -gt 2 || ( $# -eq 2 && $2 != --quick ) ]]; then usage; fi
[[ $# -eq 2 ]] && QUICK=--quick
case "$target" in
  all | native | blender)
    for name in $(group_names); do
      kind=$(group_kind "$name")
      [[ $target == all || $target == "$kind" ]] || continue
      run_group "$name"
    done ;;
  *)
    group_kind "$target" >/dev/null || usage
    run_group "$target" ;;
esac
