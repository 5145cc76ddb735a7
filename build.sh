#!/usr/bin/env bash
# Sunlit set-up, build, demo and tests on Debian 12.
#
#   ./build.sh            install what is missing, then build (build/)
#   ./build.sh demo       build, then analyse, extract and correct the bundled
#                         sample panoramas (Blender's sunrise and forest),
#                         render the probe spheres under them, and render the
#                         demo car in Blender with forest's sun recovered,
#                         into out/
#   ./build.sh test       build, then run every test: ctest, pytest, Blender,
#                         ctest again under the sanitizers (build-asan/), and
#                         the fuzz targets (build-fuzz/, fixed seed and runs)
#   ./build.sh sanitize   build every target with AddressSanitizer, Undefined-
#                         BehaviorSanitizer and LeakSanitizer (clang-14, in
#                         build-asan/), then run every C test under them
#   ./build.sh tsan       the same with ThreadSanitizer (build-tsan/); not part
#                         of ./build.sh test (a separate CI step)
#   ./build.sh bench      build, then run the benchmarks under bench/
#   ./build.sh fuzz [S]   build the fuzz targets, then run each for S seconds
#                         (default 30; tests/fuzz/run.sh, docs/reliability.md)
#   ./build.sh deps       only install the Debian packages
#
# Safe to run again: packages already present are not reinstalled and the
# build is incremental.
set -euo pipefail

cd "$(dirname "$0")"
ROOT=$(pwd)
BUILD="$ROOT/build"
# Debian's interpreter: it has python3-numpy and python3-pytest, whatever
# other python3 comes first on PATH.
PYTHON=/usr/bin/python3

PACKAGES=(
  build-essential cmake pkg-config
  libopenimageio-dev openimageio-tools python3-openimageio
  libcjson-dev
  tzdata
  fonts-dejavu-core
  libembree-dev
  python3 python3-numpy python3-pytest python3-matplotlib
  blender blender-data
  clang-14 libclang-rt-14-dev
)

log() { printf '== %s\n' "$*"; }

install_dependencies() {
  local missing=()
  for package in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$package")
    fi
  done
  if ((${#missing[@]} == 0)); then
    return
  fi
  log "installing: ${missing[*]}"
  local sudo=()
  if [[ $(id -u) -ne 0 ]]; then sudo=(sudo); fi
  "${sudo[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q \
    "${missing[@]}"
}

build() {
  install_dependencies
  log "building in build/"
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD" -j "$(nproc)"
}

demo() {
  build
  local worlds=/usr/share/blender/datafiles/studiolights/world
  mkdir -p "$ROOT/out"
  log "analysing Blender's sunrise and forest panoramas"
  "$BUILD/sunlit" analyze "$worlds/sunrise.exr" "$worlds/forest.exr"
  "$BUILD/sunlit" analyze --json "$worlds/sunrise.exr" "$worlds/forest.exr" >"$ROOT/out/analysis.jsonl"
  for name in sunrise forest; do
    "$BUILD/sunlit" extract "$worlds/$name.exr" --residual "$ROOT/out/$name-residual.exr" \
      --lights "$ROOT/out/$name-lights.json" --overlay "$ROOT/out/$name-overlay.png"
  done
  log "correcting their suns (the paper's compensation, IES clear-sky ratio)"
  for name in sunrise forest; do
    "$BUILD/sunlit" correct "$worlds/$name.exr" --compensate --ratio ies \
      --lights "$ROOT/out/$name-lights-corrected.json"
  done
  # The probe scene under each map, original / extracted / compensated side by
  # side: small and few samples, so the demo stays quick (a few seconds each).
  log "rendering the probe spheres under them (sunlit probe --compare)"
  for name in sunrise forest; do
    "$BUILD/sunlit" probe "$worlds/$name.exr" --compare --width 240 --samples 16 \
      -o "$ROOT/out/$name-probe.png"
  done
  # The demo car in Blender, headless: Sunlit with forest.exr's sun
  # recovered (compensated), bench/blender/demo.py; about a minute.
  log "rendering the demo car in Blender (Sunlit, forest.exr, the sun compensated)"
  if ! SUNLIT_LIBRARY="$BUILD/libsunlit.so" SUNLIT_ROOT="$ROOT" \
    blender -b --factory-startup --python-exit-code 1 -P "$ROOT/bench/blender/demo.py" \
    -- --out "$ROOT/out" >"$ROOT/out/demo-car.log" 2>&1; then
    tail -n 40 "$ROOT/out/demo-car.log"
    echo "demo: the Blender render failed (log: out/demo-car.log)" >&2
    return 1
  fi
  grep '^demo:' "$ROOT/out/demo-car.log"
  log "wrote out/: analysis.jsonl and, per map, -residual.exr, -lights.json, -overlay.png,"
  log "  -lights-corrected.json, -probe.png; demo-car.blend, .png, .exr, -sun.json,"
  log "  -before-after.png"
}

run_tests() {
  build
  log "C tests (ctest)"
  (cd "$BUILD" && ctest --output-on-failure -j 2)
  log "Python tests (pytest)"
  SUNLIT_LIBRARY="$BUILD/libsunlit.so" SUNLIT_CLI="$BUILD/sunlit" \
    "$PYTHON" -m pytest -q -p no:cacheprovider "$ROOT/tests/py"
  log "Blender tests (blender -b)"
  local failed=0 passed=0
  for script in "$ROOT"/tests/blender/test_*.py; do
    [[ -e "$script" ]] || continue
    if SUNLIT_LIBRARY="$BUILD/libsunlit.so" SUNLIT_ROOT="$ROOT" \
      blender -b --factory-startup --python-exit-code 1 -P "$script" >"$BUILD/$(basename "$script").log" 2>&1; then
      passed=$((passed + 1))
    else
      failed=$((failed + 1))
      echo "FAILED: $script"; tail -n 40 "$BUILD/$(basename "$script").log"
    fi
  done
  echo "blender: $passed passed, $failed failed"
  ((failed == 0))
  sanitize_tests
  fuzz_tests
}

# A sanitizer build of the whole project in its own folder (never build/):
# the C tests run under it with the options and suppressions that
# CMakeLists.txt gives them (tests/sanitizers/, docs/reliability.md).
build_sanitized() {
  local folder=$1 sanitizers=$2
  install_dependencies
  log "building with -fsanitize=$sanitizers in $(basename "$folder")/"
  cmake -S "$ROOT" -B "$folder" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    "-DSUNLIT_SANITIZE=$sanitizers" >/dev/null
  cmake --build "$folder" -j "$(nproc)"
}

sanitize_tests() {
  build_sanitized "$ROOT/build-asan" address,undefined
  log "C tests under AddressSanitizer, UndefinedBehaviorSanitizer, LeakSanitizer"
  (cd "$ROOT/build-asan" && ctest --output-on-failure -j 2)
}

# ThreadSanitizer: every C test (test_races, test_device and test_environment
# are the ones written for it; the rest costs under a minute more).
tsan_tests() {
  build_sanitized "$ROOT/build-tsan" thread
  log "C tests under ThreadSanitizer"
  (cd "$ROOT/build-tsan" && ctest --output-on-failure -j 2)
}

# The libFuzzer targets, built by clang with ASan and UBSan in their own
# folder (never in build/), then run from the committed seeds with a fixed
# seed and a fixed number of runs: deterministic, about 2 minutes.
build_fuzz() {
  install_dependencies
  log "building the fuzz targets in build-fuzz/"
  cmake -S "$ROOT/tests/fuzz" -B "$ROOT/build-fuzz" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 >/dev/null
  cmake --build "$ROOT/build-fuzz" -j "$(nproc)"
}

fuzz_tests() {
  build_fuzz
  log "fuzz targets (tests/fuzz/run.sh --ci)"
  "$ROOT/tests/fuzz/run.sh" --ci
}

bench() {
  build
  for b in "$BUILD"/bench_*; do
    [[ -x "$b" ]] || continue
    [[ $(basename "$b") == bench_brdf ]] && continue # below, with its plot
    log "$(basename "$b")"
    "$b"
  done
  # The BRDF resolution study, and its plot for docs/brdf.md.
  log "bench_brdf"
  mkdir -p "$ROOT/out"
  "$BUILD/bench_brdf" | tee "$ROOT/out/brdf_resolution.tsv"
  "$PYTHON" "$ROOT/bench/plot_brdf.py" "$ROOT/out/brdf_resolution.tsv" \
    "$ROOT/docs/img/brdf_resolution.png"
  # The suggested sky pixels on Blender's forest and city, for docs/correction.md.
  log "plot_sky_pixels"
  SUNLIT_LIBRARY="$BUILD/libsunlit.so" SUNLIT_CLI="$BUILD/sunlit" "$PYTHON" \
    "$ROOT/bench/plot_sky_pixels.py" "$ROOT/docs/img/sky-pixels-forest-city.png"
  for b in "$ROOT"/bench/bench_*.py; do
    [[ -e "$b" ]] || continue
    log "$(basename "$b")"
    SUNLIT_LIBRARY="$BUILD/libsunlit.so" "$PYTHON" "$b"
  done
}

case "${1:-build}" in
  build) build ;;
  deps) install_dependencies ;;
  demo) demo ;;
  test) run_tests ;;
  bench) bench ;;
  fuzz) build_fuzz; "$ROOT/tests/fuzz/run.sh" "${2:-30}" ;;
  sanitize) sanitize_tests ;;
  tsan) tsan_tests ;;
  *) echo "usage: $0 [build|demo|test|sanitize|tsan|bench|fuzz [SECONDS]|deps]" >&2; exit 2 ;;
esac
