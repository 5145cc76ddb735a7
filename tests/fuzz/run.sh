#!/usr/bin/env bash
# Run Sunlit's libFuzzer targets (tests/fuzz/fuzz_*.c, built in build-fuzz/).
#
#   tests/fuzz/run.sh [SECONDS_PER_TARGET]   a campaign: every target for that
#                                            long (default 30), growing its
#                                            corpus in build-fuzz/corpus/<target>
#   tests/fuzz/run.sh --ci                   what ./build.sh test runs: fixed
#                                            seed and a fixed number of runs per
#                                            target from the committed seeds
#                                            only, so the result never depends
#                                            on chance or on machine speed
#
# Crashes, leaks and undefined behaviour stop a target; the input is kept in
# build-fuzz/artifacts/<target>/ (reproduce with build-fuzz/fuzz_<target> FILE).
# Ends with "fuzz: N passed, M failed" and exits 1 if any target failed.
# FUZZ_TARGETS="ddr tzif" limits the run to some targets. FUZZ_JOBS targets
# run at a time (default: one per core; each target is one process on one
# thread), each reported as it ends.
set -uo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${SUNLIT_FUZZ_BUILD:-$ROOT/build-fuzz}
SEEDS=$ROOT/tests/fuzz/corpus

# Per target: the largest input worth trying (bytes; larger ones only slow
# the search) and the runs of the --ci mode, chosen so that all targets
# together take about 2 minutes of one vCPU each (docs/reliability.md).
declare -A MAX_LEN=([ddr]=4096 [merl]=1024 [datetime]=64 [tzif]=4096 [detect]=6200 [cli]=512
                 [scene]=1024 [scene_update]=1024)
# Options of one target only: the CLI's messages on stderr (one per refused
# argument) would flood the log.
declare -A EXTRA_OPTIONS=([cli]=-close_fd_mask=2)
declare -A CI_RUNS=([ddr]=50000 [merl]=1000 [datetime]=1000000 [tzif]=15000 [detect]=15000
                    [cli]=150000 [scene]=2000 [scene_update]=1000)

ci=0
seconds=30
case "${1:-}" in
  --ci) ci=1 ;;
  "") ;;
  *[!0-9]*) echo "usage: $0 [SECONDS_PER_TARGET | --ci]" >&2; exit 2 ;;
  *) seconds=$1 ;;
esac

targets=${FUZZ_TARGETS:-ddr merl datetime tzif detect cli scene scene_update}
jobs=${FUZZ_JOBS:-$(nproc)}
results=$(mktemp -d)
trap 'rm -rf "$results"' EXIT

# run_target TARGET: one target, its report to $results/TARGET (the first
# line "ok" or "failed", then the lines to print).
run_target() {
  local target=$1
  local binary=$BUILD/fuzz_$target
  if [[ ! -x $binary ]]; then
    printf 'failed\nFAILED: %s: %s is not built\n' "$target" "$binary" >"$results/$target"
    return
  fi
  artifacts=$BUILD/artifacts/$target
  mkdir -p "$artifacts"
  log=$BUILD/fuzz_$target.log
  if ((ci)); then
    # A fresh output folder each time: new inputs never feed the next run.
    work=$(mktemp -d)
    # A fixed seed alone does not fix the inputs tried: libFuzzer's
    # comparison tracing and input reduction feed back values that move
    # with the addresses ASLR picks (fuzz_detect kept 2397 or 2452 features
    # after 100 000 runs), so both are off and ASLR is off for the run.
    options=(-seed=1 "-runs=${CI_RUNS[$target]}" -use_cmp=0 -reduce_inputs=0)
    launcher=()
    if setarch "$(uname -m)" -R true 2>/dev/null; then
      launcher=(setarch "$(uname -m)" -R)
    fi
  else
    work=$BUILD/corpus/$target
    mkdir -p "$work"
    options=("-max_total_time=$seconds")
    launcher=()
  fi
  start=$(date +%s)
  "${launcher[@]}" "$binary" "${options[@]}" "-max_len=${MAX_LEN[$target]}" -timeout=30 -rss_limit_mb=2048 \
    -print_final_stats=1 ${EXTRA_OPTIONS[$target]:-} "-artifact_prefix=$artifacts/" "$work" \
    "$SEEDS/$target" >"$log" 2>&1
  status=$?
  elapsed=$(($(date +%s) - start))
  ((ci)) && rm -rf "$work"
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  {
    if ((status == 0)); then echo ok; else echo failed; fi
    ((ci)) && grep -h '^#.*DONE' "$log" | sed 's/ *exec.s: [0-9]*//; s/ *rss: [0-9]*Mb//; s/^/  /'
    if ((status == 0)); then
      echo "fuzz_$target: ok, ${runs:-?} runs in ${elapsed} s"
    else
      echo "FAILED: fuzz_$target (exit $status after ${elapsed} s; input in $artifacts/)"
      grep -E "ERROR|runtime error|SUMMARY" "$log" | head -n 5
    fi
  } >"$results/$target.part"
  mv "$results/$target.part" "$results/$target"
}

running=0
for target in $targets; do
  if ((running >= jobs)); then
    wait -n
    running=$((running - 1))
  fi
  run_target "$target" &
  running=$((running + 1))
done
wait
passed=0
failed=0
for target in $targets; do
  if [[ $(head -n 1 "$results/$target" 2>/dev/null) == ok ]]; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
  fi
  tail -n +2 "$results/$target" 2>/dev/null || echo "FAILED: fuzz_$target: no report"
done
echo "fuzz: $passed passed, $failed failed ($jobs at a time)"
((failed == 0))
