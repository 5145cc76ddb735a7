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
#                         ctest again under the sanitizers (build-asan/), the
#                         threaded tests under ThreadSanitizer (build-tsan/),
#                         and the fuzz targets (build-fuzz/, fixed seed and runs);
#                         each stage logs to build/test-logs/<stage>.log, and
#                         the run ends with failed stages' last lines, a table
#                         of stage times, the slowest Blender scripts and every
#                         skip with its reason (docs/reliability.md)
#   ./build.sh sanitize   build every target with AddressSanitizer, Undefined-
#                         BehaviorSanitizer and LeakSanitizer (clang-14, in
#                         build-asan/), then run every C test under them
#   ./build.sh tsan       the same with ThreadSanitizer (build-tsan/): every C
#                         test (./build.sh test runs the threaded ones only)
#   ./build.sh bench      build, then run every benchmark that needs no
#                         Blender (bench/run.sh native; bench/run.sh --list)
#   ./build.sh fuzz [S]   build the fuzz targets, then run each for S seconds
#                         (default 30; tests/fuzz/run.sh, docs/reliability.md)
#   ./build.sh deps       only install the Debian packages
#
# Every target but deps also installs the Blender add-on with its library
# into the user's add-ons of Debian's Blender and of the bpy module (the
# "bpy lane": current Blender as a Python module, in a virtual environment
# under ${XDG_CACHE_HOME:-~/.cache}/sunlit/), enables it in their
# preferences, and writes build/sunlit-addon-<version>.zip (docs/addon.md).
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
  # The compiler cache of the four builds (CMakeLists.txt, SUNLIT_CCACHE).
  ccache
  libopenimageio-dev openimageio-tools python3-openimageio
  libcjson-dev
  tzdata
  fonts-dejavu-core
  libembree-dev
  python3 python3-numpy python3-pytest python3-matplotlib python3-venv
  # pytest -n: the Python tests on every core (./build.sh test).
  python3-pytest-xdist
  blender blender-data
  clang-14 libclang-rt-14-dev
  # The farm's Slurm test starts its own one-node cluster from these
  # (tests/blender/slurm_cluster.py); the packages' services stay unused.
  slurm-wlm munge
  # bench/embree_share.sh samples Cycles' and Sunlit's render threads with it.
  linux-perf
)

# The bpy lane: Blender as a Python module from PyPI, the release verified
# with the add-on (it needs Debian 12's Python 3.11). Its virtual
# environment lives outside the checkout so that CI's fresh clone reuses it.
BPY_VERSION=5.0.1
BPY_VENV="${XDG_CACHE_HOME:-$HOME/.cache}/sunlit/bpy-$BPY_VERSION"
BPY_PYTHON=""   # its interpreter, once bpy_lane found it ready
BPY_SKIPPED=""  # why the lane is skipped, once it is

log() { printf '== %s\n' "$*"; }

# Debian's Blender embeds the system Python but takes its prefix from the
# first python3 on PATH: another one first (pyenv, an active venv) would
# hide Debian's numpy from it. /usr/bin goes first for it.
debian_blender() { PATH="/usr/bin:$PATH" blender "$@"; }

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
  install_addon
}

# Make the bpy lane's virtual environment if it is not there (once: bpy is
# a large download), or say loudly why it cannot be had. Never fails: a
# machine without PyPI still builds and tests under Debian's Blender.
bpy_lane() {
  [[ -n $BPY_PYTHON || -n $BPY_SKIPPED ]] && return 0
  local python="$BPY_VENV/bin/python" venv_log="$BUILD/bpy-venv.log"
  local check="import bpy, numpy; assert bpy.app.version_string.startswith('$BPY_VERSION'), bpy.app.version_string"
  if [[ -e $BPY_VENV/.sunlit-ready ]] && "$python" -c "$check" >/dev/null 2>&1; then
    BPY_PYTHON=$python
    return 0
  fi
  log "bpy lane: creating ${BPY_VENV/#$HOME/\~} with bpy $BPY_VERSION from PyPI (once; a large download)"
  rm -rf "$BPY_VENV"
  mkdir -p "$(dirname "$BPY_VENV")" "$BUILD"
  local why=""
  if ! "$PYTHON" -m venv "$BPY_VENV" >"$venv_log" 2>&1; then
    why="python3 -m venv failed ($(tail -n 1 "$venv_log"))"
  elif ! "$python" -m pip install --disable-pip-version-check --timeout 60 --retries 2 \
    "bpy==$BPY_VERSION" numpy >>"$venv_log" 2>&1; then
    why="pip could not install bpy==$BPY_VERSION (PyPI unreachable?): $(grep -m 1 '^ERROR' "$venv_log" || tail -n 1 "$venv_log")"
  elif ! "$python" -c "$check" >>"$venv_log" 2>&1; then
    why="import bpy failed in the new environment ($(tail -n 1 "$venv_log"))"
  fi
  if [[ -n $why ]]; then
    rm -rf "$BPY_VENV"
    BPY_SKIPPED=$why
    printf '\n!!\n!! bpy lane SKIPPED: %s\n!! (no install into, and no tests under, current Blender; log: build/bpy-venv.log)\n!!\n\n' "$why"
    return 0
  fi
  touch "$BPY_VENV/.sunlit-ready"
  BPY_PYTHON=$python
}

# Install the add-on + library as a copy into one Blender's user add-ons and
# enable it in that user's preferences. $1 names the Blender; the rest runs
# a Python expression in it ("$@" EXPR) or a script with arguments.
install_into() {
  local name=$1 kind=$2 addons
  local ask='import bpy; print("SUNLIT_ADDONS=" + bpy.utils.user_resource("SCRIPTS", path="addons", create=True))'
  local enable_log="$BUILD/install-$kind.log"
  if [[ $kind == blender ]]; then
    addons=$(debian_blender -b --factory-startup --python-expr "$ask" 2>/dev/null | sed -n 's/^SUNLIT_ADDONS=//p')
  else
    addons=$("$BPY_PYTHON" -c "$ask" 2>/dev/null | sed -n 's/^SUNLIT_ADDONS=//p')
  fi
  if [[ -z $addons ]]; then
    echo "$name: could not ask it for its user add-ons folder" >&2
    return 1
  fi
  "$PYTHON" "$ROOT/addon/install.py" copy --source "$ROOT/addon/sunlit" \
    --library "$BUILD/libsunlit.so" --into "$addons" >/dev/null
  # Without --factory-startup: the user's own preferences are loaded,
  # changed and saved (factory ones saved would replace them).
  local status=0
  if [[ $kind == blender ]]; then
    SUNLIT_LIBRARY="" debian_blender -b --python-exit-code 1 -P "$ROOT/addon/install.py" -- \
      enable --expect "$addons/sunlit" >"$enable_log" 2>&1 || status=$?
  else
    env -u SUNLIT_LIBRARY "$BPY_PYTHON" "$ROOT/addon/install.py" enable \
      --expect "$addons/sunlit" >"$enable_log" 2>&1 || status=$?
  fi
  if ((status != 0)); then
    echo "$name: enabling the add-on failed:" >&2
    tail -n 20 "$enable_log" >&2
    return 1
  fi
  log "add-on installed and enabled: $name, ${addons/#$HOME/\~}/sunlit"
}

install_addon() {
  local version zip
  version=$("$PYTHON" "$ROOT/addon/install.py" version --source "$ROOT/addon/sunlit")
  zip="$BUILD/sunlit-addon-$version.zip"
  "$PYTHON" "$ROOT/addon/install.py" zip --source "$ROOT/addon/sunlit" \
    --library "$BUILD/libsunlit.so" --output "$zip" >/dev/null
  log "add-on zip for Install from Disk: build/$(basename "$zip")"
  install_into "Debian's Blender $(debian_blender --version 2>/dev/null | sed -n '1s/^Blender //p')" blender
  bpy_lane
  if [[ -n $BPY_PYTHON ]]; then
    install_into "bpy module $BPY_VERSION" bpy
  fi
}

demo() {
  build
  local worlds=/usr/share/blender/datafiles/studiolights/world
  mkdir -p "$ROOT/out"
  # Interior and studio beside them show the classification: their lamps
  # are not a sun, and no correction scales them.
  log "analysing Blender's sunrise and forest panoramas (and interior, studio: not daylight)"
  local analysed=("$worlds/sunrise.exr" "$worlds/forest.exr" "$worlds/interior.exr"
                  "$worlds/studio.exr")
  "$BUILD/sunlit" analyze "${analysed[@]}"
  "$BUILD/sunlit" analyze --json "${analysed[@]}" >"$ROOT/out/analysis.jsonl"
  for name in sunrise forest; do
    "$BUILD/sunlit" extract "$worlds/$name.exr" --residual "$ROOT/out/$name-residual.exr" \
      --lights "$ROOT/out/$name-lights.json" --overlay "$ROOT/out/$name-overlay.png"
  done
  log "correcting their suns (the paper's compensation, to the fitted sky's own sun:sky ratio)"
  for name in sunrise forest; do
    "$BUILD/sunlit" correct "$worlds/$name.exr" --compensate \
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
  log "  -before-after.png, -composite.png (the car over its backplate, the ground a shadow catcher)"
}

# ---- ./build.sh test: stages, their logs and the summary ----------------
#
# Each stage's output goes to build/test-logs/<stage>.log; its end prints
# one line (result, seconds, the log's last line). A stage may run beside
# others (the sanitizer stages, marked in STAGE_BESIDE). The run ends with
# the logs' last lines of every failed stage, the table of stages (name,
# seconds, passed/failed/skipped), each Blender lane's slowest scripts,
# every skipped lane or test with its reason, and one verdict line.
TEST_LOGS="$BUILD/test-logs"
STAGE_ORDER=()
declare -A STAGE_BESIDE=()
# A stage's command exits with this to say it skipped (its last line why).
SKIP_STATUS=77

# stage_run NAME COMMAND...: run COMMAND as stage NAME and wait for it: its
# output to build/test-logs/NAME.log, its result, seconds and CPU seconds
# to NAME.result, and one line at its end; it returns 0 (the result is in
# the file). Call it in a subshell of its own (its CPU time is that shell's
# children's), and not in an || or && list, so that set -e holds in it.
stage_run() {
  local name=$1 start status=0 seconds cpu result
  shift
  start=$EPOCHREALTIME
  ("$@") >"$TEST_LOGS/$name.log" 2>&1 </dev/null &
  wait $! || status=$?
  seconds=$(awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.0f", b - a }')
  # The CPU time of the stage's processes (user + system, the second line
  # of `times`, run in this shell: in $(...) it would count a subshell's
  # children): beside the wall time, how many cores it kept busy.
  times >"$TEST_LOGS/$name.times"
  cpu=$(awk 'NR == 2 { n = split($0, t, " "); s = 0
    for (i = 1; i <= n; i++) { split(t[i], p, "m"); s += p[1] * 60 + p[2] } printf "%.0f", s }' \
    "$TEST_LOGS/$name.times")
  case $status in
    0) result=passed ;;
    "$SKIP_STATUS") result=skipped ;;
    *) result=failed ;;
  esac
  printf '%s\t%s\t%s\t%s\t%s\n' "$result" "$seconds" "$cpu" "$start" "$EPOCHREALTIME" \
    >"$TEST_LOGS/$name.result"
  printf '== %-16s %-7s %5s s (CPU %s s) | %s\n' "$name" "$result" "$seconds" "$cpu" \
    "$(grep -v '^[[:space:]]*$' "$TEST_LOGS/$name.log" | tail -n 1 | cut -c 1-90)"
}

# stage NAME COMMAND...: run stage NAME now, waiting for it.
stage() {
  STAGE_ORDER+=("$1")
  (stage_run "$@")
}

stage_result() { cut -f "$2" "$TEST_LOGS/$1.result" 2>/dev/null || echo "${3:-}"; }

# The last lines of ./build.sh test; exits 1 when a stage failed.
test_summary() {
  local total name result failed=() skipped_stages=()
  total=$(awk -v a="$RUN_START" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.0f", b - a }')
  for name in "${STAGE_ORDER[@]}"; do
    result=$(stage_result "$name" 1 failed)
    if [[ $result == failed ]]; then
      failed+=("$name")
      printf '\n!! stage %s FAILED; the last lines of build/test-logs/%s.log:\n' "$name" "$name"
      tail -n 40 "$TEST_LOGS/$name.log" | sed 's/^/    /'
    fi
    [[ $result == skipped ]] && skipped_stages+=("$name")
  done
  printf '\n== stage times (%s cores; %s)\n' "$(nproc)" \
    "load average at the start: $RUN_LOAD; at the end: $(cut -d ' ' -f 1-3 /proc/loadavg)"
  printf '   %-16s %8s %8s  %s\n' stage seconds "CPU s" result
  for name in "${STAGE_ORDER[@]}"; do
    printf '   %-16s %8s %8s  %s\n' "$name${STAGE_BESIDE[$name]:+ &}" \
      "$(stage_result "$name" 2 -)" "$(stage_result "$name" 3 -)" "$(stage_result "$name" 1 failed)"
  done
  printf '   %-16s %8s %8s  (the whole run; & ran beside other stages)\n' total "$total" ""
  # How much of the sanitizer stages the tests of build/ hid: the time the
  # run went on after the Blender stage ended.
  if [[ -n ${BLENDER_END:-} ]]; then
    awk -v a="$BLENDER_END" -v b="$EPOCHREALTIME" \
      'BEGIN { printf "== the sanitizer stages went on %.0f s after the Blender stage\n", b - a }'
  fi
  grep -h -E '^(\[[a-z]+\] )? *lane [a-z]+: [0-9]+ s in all' "$TEST_LOGS"/*.log 2>/dev/null \
    | sed 's/^ */== /' || true
  grep -h '^slowest under lane' "$TEST_LOGS"/*.log 2>/dev/null | sed 's/^/== /' || true
  # Every skip: pytest's -rs lines, the Blender runner's !! lines (and the
  # scripts it ran under one lane only), the SKIPPED: lines of the C tests
  # and of the Blender scripts, a stage's why.
  grep -h -E '^(SKIPPED \[|SKIPPED: |!! .*SKIPPED|!! .* runs under lane )' "$TEST_LOGS"/*.log \
    2>/dev/null \
    | sort -u | sed 's/^/!! /; s/^!! !! /!! /' || true
  for name in "${skipped_stages[@]}"; do
    printf '!! stage %s SKIPPED: %s\n' "$name" "$(grep -v '^[[:space:]]*$' "$TEST_LOGS/$name.log" | tail -n 1)"
  done
  if ((${#failed[@]})); then
    printf 'test: FAILED: %s (%s s)\n' "${failed[*]}" "$total"
    return 1
  fi
  printf 'test: every stage passed%s (%s s)\n' \
    "${skipped_stages[*]:+, skipped: ${skipped_stages[*]}}" "$total"
}

run_tests() {
  RUN_START=$EPOCHREALTIME
  RUN_LOAD=$(cut -d ' ' -f 1-3 /proc/loadavg)
  mkdir -p "$TEST_LOGS"
  rm -f "$TEST_LOGS"/*.log "$TEST_LOGS"/*.result "$TEST_LOGS"/*.env "$TEST_LOGS"/*.times
  log "every stage logs to build/test-logs/<stage>.log; the table of stages comes last"
  stage build build_stage
  if [[ $(stage_result build 1 failed) != passed ]]; then
    test_summary
    return 1
  fi
  # shellcheck source=/dev/null
  source "$TEST_LOGS/bpy-lane.env"  # BPY_PYTHON or BPY_SKIPPED, as the build found them
  # The sanitizer and fuzz builds (clang, three more compilations of the
  # library) and their tests, in two chains at the lowest priority beside
  # the tests of build/ (sanitizer_stages): they take the CPU those leave idle
  # (pytest's and Blender's single-threaded stretches, child processes
  # starting, the farm waiting on its queue).
  local sanitizer_stages=(asan-build asan-ctest tsan-build tsan-ctest fuzz-build fuzz) name
  for name in "${sanitizer_stages[@]}"; do
    STAGE_BESIDE[$name]=1
  done
  lowest_priority sanitizer_stages &
  local sanitizers=$!
  stage ctest ctest_stage "$BUILD"
  stage pytest pytest_stage
  stage blender blender_tests
  BLENDER_END=$EPOCHREALTIME
  STAGE_ORDER+=("${sanitizer_stages[@]}")  # the table lists them after the stages they ran beside
  # Nothing else of the run's is left to yield to: the sanitizer stages
  # still going back to the normal priority (where allowed: lowering a nice
  # value needs root), so that other users' work does not starve them.
  normal_priority "$sanitizers"
  wait "$sanitizers" || true
  test_summary
}

# The build, and the bpy lane's state for the stages after it.
build_stage() {
  build
  printf 'BPY_PYTHON=%q\nBPY_SKIPPED=%q\n' "$BPY_PYTHON" "$BPY_SKIPPED" >"$TEST_LOGS/bpy-lane.env"
}

# ctest_stage FOLDER [TEST...]: the C tests of that build (every one, or
# those named), then the SKIPPED: lines they printed (ctest keeps every
# test's output in Testing/Temporary/LastTest.log).
ctest_stage() {
  local folder=$1 status=0
  shift
  local pattern=()
  if (($#)); then
    pattern=(-R "^($(IFS='|'; echo "$*"))\$")
  fi
  (cd "$folder" && ctest --output-on-failure -j "$(nproc)" "${pattern[@]}") || status=$?
  grep -h '^SKIPPED: ' "$folder/Testing/Temporary/LastTest.log" 2>/dev/null || true
  return "$status"
}

# The Python tests, a file per worker and a worker per core (pytest-xdist;
# --dist loadfile keeps a file's module fixtures made once), with the
# reasons of the skipped (-rs) and the slowest tests. They start the
# `sunlit` program through the fork server (tests/fork_server/), which pays
# the program's start once instead of at each of some 350 commands.
pytest_stage() {
  SUNLIT_LIBRARY="$BUILD/libsunlit.so" SUNLIT_CLI="$BUILD/sunlit" \
    "$ROOT/tests/fork_server/with_fork_server.sh" "$BUILD" \
    "$PYTHON" -m pytest -q -p no:cacheprovider -n "$(nproc)" --dist loadfile -rs \
    --durations=15 "$ROOT/tests/py"
}

# Whether PyPI answers ('' when it does, else why not): under CI a missing
# bpy lane is excused only by PyPI out of reach.
pypi_unreachable() {
  "$PYTHON" - "${PIP_INDEX_URL:-https://pypi.org/simple}" <<'PY'
import sys, urllib.request
url = sys.argv[1].rstrip("/") + "/bpy/"
try:
    urllib.request.urlopen(url, timeout=15).close()
except Exception as error:  # any failure to get the page is "unreachable"
    print("%s: %s" % (url, error))
PY
}

# Every tests/blender/test_*.py under Debian's Blender and under the bpy
# module (tests/blender/run.py: logs and times in build/blender-tests/).
# Without the bpy lane the stage still runs Debian's Blender's, then fails
# under CI unless PyPI is out of reach (the lane's skip is then reported).
blender_tests() {
  log "Blender tests (Debian's blender -b, and the bpy $BPY_VERSION module)"
  local lanes=(--lane "blender=blender") status=0 unreachable=""
  if [[ -n $BPY_PYTHON ]]; then
    lanes+=(--lane "bpy=$BPY_PYTHON")
  else
    unreachable=$(pypi_unreachable)
    if [[ -n ${CI:-} && -z $unreachable ]]; then
      lanes+=(--skipped "bpy=$BPY_SKIPPED; PyPI is reachable, so under CI this fails the run")
    else
      lanes+=(--skipped "bpy=$BPY_SKIPPED${unreachable:+; PyPI unreachable: $unreachable}")
    fi
  fi
  SUNLIT_LIBRARY="$BUILD/libsunlit.so" SUNLIT_ROOT="$ROOT" SUNLIT_CLI="$BUILD/sunlit" \
    "$PYTHON" "$ROOT/tests/blender/run.py" "${lanes[@]}" --parallel \
    --logs "$BUILD/blender-tests" "$ROOT"/tests/blender/test_*.py || status=$?
  if [[ -z $BPY_PYTHON && -n ${CI:-} && -z $unreachable ]]; then
    echo "blender: FAILED: the bpy lane is missing under CI and PyPI is reachable"
    return 1
  fi
  return "$status"
}

# lowest_priority COMMAND...: COMMAND (a function too) and its children at
# nice 19, so that they take only the CPU that other work leaves idle.
lowest_priority() {
  renice -n 19 -p "$BASHPID" >/dev/null
  "$@"
}

# normal_priority PID: PID and every process under it back to nice 0, if
# this user may (best effort).
normal_priority() {
  local pids=("$1") i=0
  while ((i < ${#pids[@]})); do
    mapfile -t -O "${#pids[@]}" pids < <(ps -o pid= --ppid "${pids[i]}" 2>/dev/null | tr -d ' ')
    i=$((i + 1))
  done
  renice -n 0 -p "${pids[@]}" >/dev/null 2>&1 || true
}

# The sanitizer stages of ./build.sh test (run_tests names them in its
# table). AddressSanitizer's build first and alone: its chain (the build,
# then the longest tests of the run) is the run's critical path, and alone
# it takes all the CPU the Blender stage leaves idle, so its tests can start
# while that stage still runs. Then two chains side by side: ASan's tests,
# and ThreadSanitizer's build and tests then the fuzz targets'. Each build's
# tests run if it built. Two chains keep both cores busy once the stages
# they yield to have ended, where one chain's single-threaded stretches (a
# link, the last test) would leave one idle. (With the three builds side by
# side, as before 2026-12-25, the ASan build finished after the Blender
# stage and its tests ran alone at the end: 984 s, against about 880 s
# expected this way; docs/reliability.md, "The whole test run".)
sanitizer_stages() {
  (stage_run asan-build build_sanitized "$ROOT/build-asan" address,undefined)
  local asan=""
  if [[ $(stage_result asan-build 1 failed) == passed ]]; then
    (stage_run asan-ctest ctest_stage "$ROOT/build-asan") &
    asan=$!
  else
    not_run asan-ctest asan-build
  fi
  sanitizer_stage_pair tsan-build tsan-ctest "$ROOT/build-tsan" thread "${TSAN_THREADED_TESTS[@]}"
  (stage_run fuzz-build build_fuzz)
  if [[ $(stage_result fuzz-build 1 failed) == passed ]]; then
    (stage_run fuzz "$ROOT/tests/fuzz/run.sh" --ci)
  else
    not_run fuzz fuzz-build
  fi
  if [[ -n $asan ]]; then
    wait "$asan" || true
  fi
}

# sanitizer_stage_pair BUILD_STAGE TEST_STAGE FOLDER SANITIZERS [TEST...]:
# the sanitizer build of those tests (every target without them), then
# ctest of them there.
sanitizer_stage_pair() {
  local built=$1 tested=$2 folder=$3 sanitizers=$4
  shift 4
  (stage_run "$built" build_sanitized "$folder" "$sanitizers" "$@")
  if [[ $(stage_result "$built" 1 failed) == passed ]]; then
    (stage_run "$tested" ctest_stage "$folder" "$@")
  else
    not_run "$tested" "$built"
  fi
}

# not_run STAGE BECAUSE: STAGE's result when the stage it needs failed.
not_run() {
  echo "not run: $2 failed" >"$TEST_LOGS/$1.log"
  printf 'not-run\t-\t-\t%s\t%s\n' "$EPOCHREALTIME" "$EPOCHREALTIME" >"$TEST_LOGS/$1.result"
}

# The sanitizer and fuzz builds' optimisation and debug information: line
# tables only (function, file and line in every sanitizer report, inlined
# frames included), which compile faster than full -g's types and
# variables; a debugger session wants a build of its own.
SANITIZER_DEBUG_INFO=(
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG"
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG")

# A sanitizer build of the whole project in its own folder (never build/):
# the C tests run under it with the options and suppressions that
# CMakeLists.txt gives them (tests/sanitizers/, docs/reliability.md).
# build_sanitized FOLDER SANITIZERS [TARGET...]: every target, or the ones named.
build_sanitized() {
  local folder=$1 sanitizers=$2
  shift 2
  install_dependencies
  log "building with -fsanitize=$sanitizers in $(basename "$folder")/${*:+: $*}"
  cmake -S "$ROOT" -B "$folder" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    "${SANITIZER_DEBUG_INFO[@]}" -DSUNLIT_BENCHMARKS=OFF \
    "-DSUNLIT_SANITIZE=$sanitizers" >/dev/null
  cmake --build "$folder" -j "$(nproc)" ${*:+--target "$@"}
}

sanitize_tests() {
  build_sanitized "$ROOT/build-asan" address,undefined
  log "C tests under AddressSanitizer, UndefinedBehaviorSanitizer, LeakSanitizer"
  (cd "$ROOT/build-asan" && ctest --output-on-failure -j 2)
}

# ThreadSanitizer: every C test (test_races, test_device and test_environment
# are the ones written for it; the rest costs about two minutes more).
tsan_tests() {
  build_sanitized "$ROOT/build-tsan" thread
  log "C tests under ThreadSanitizer"
  (cd "$ROOT/build-tsan" && ctest --output-on-failure -j 2)
}

# What ./build.sh test runs under ThreadSanitizer: the tests whose work runs
# on several threads (the races, the device's pool, the environment's
# parallel build, renders started, read, cancelled and destroyed from other
# threads), built alone with the library: about a minute on 2 cores.
TSAN_THREADED_TESTS=(test_races test_device test_environment test_render)

# The libFuzzer targets, built by clang with ASan and UBSan in their own
# folder (never in build/), then run from the committed seeds with a fixed
# seed and a fixed number of runs: deterministic, about 2 minutes.
build_fuzz() {
  install_dependencies
  log "building the fuzz targets in build-fuzz/"
  cmake -S "$ROOT/tests/fuzz" -B "$ROOT/build-fuzz" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    "${SANITIZER_DEBUG_INFO[@]}" >/dev/null
  cmake --build "$ROOT/build-fuzz" -j "$(nproc)"
}

bench() {
  # Every benchmark that needs no Blender, group by group (bench/run.sh
  # --list names them; `bench/run.sh all` adds the Blender ones).
  build
  "$ROOT/bench/run.sh" native
}

case "${1:-build}" in
  build) build ;;
  deps) install_dependencies ;;
  demo) demo ;;
  test) run_tests ;;
  bench) bench ;;
  fuzz) build; build_fuzz; "$ROOT/tests/fuzz/run.sh" "${2:-30}" ;;
  sanitize) build; sanitize_tests ;;
  tsan) build; tsan_tests ;;
  *) echo "usage: $0 [build|demo|test|sanitize|tsan|bench|fuzz [SECONDS]|deps]" >&2; exit 2 ;;
esac
