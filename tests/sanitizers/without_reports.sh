#!/bin/bash
# without_reports.sh FOLDER COMMAND...: run COMMAND with every sanitizer
# report written to FOLDER (ASan's and UBSan's log_path, one file per
# process), and fail when any process wrote one, printing them.
#
# A pytest run cannot see every report by its exit status: a process that
# fails its check at exit (an xdist worker's interpreter tearing down its
# objects, a child the test does not wait on) reports after its results
# are in, and the run still passes. The files cannot be missed.
set -u
folder=$1
shift
rm -rf "$folder"
mkdir -p "$folder"
export ASAN_OPTIONS="${ASAN_OPTIONS:-}:log_path=$folder/report"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-}:log_path=$folder/report"
# In a session of its own, so that what it leaves behind can be stopped: a
# process that fails its check leaves its llvm-symbolizer running, holding
# the test's output pipe open, and ctest would wait for it until its timeout.
status=0
setsid "$@" &
pid=$!
wait "$pid" || status=$?
kill -- -"$pid" 2>/dev/null || true
shopt -s nullglob
reports=("$folder"/report.*)
if ((${#reports[@]})); then
  for report in "${reports[@]}"; do
    echo "== sanitizer report $report:"
    cat "$report"
  done
  echo "FAILED: ${#reports[@]} process(es) wrote a sanitizer report (above)"
  exit 1
fi
exit "$status"
