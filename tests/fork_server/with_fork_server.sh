#!/bin/bash
# with_fork_server.sh BUILD COMMAND...: run COMMAND with the `sunlit` program
# of the build folder BUILD started through the fork server: SUNLIT_CLI is
# BUILD/sunlit-forked and SUNLIT_FORK_SERVER the server's socket for COMMAND
# and its children (fork_server.c says why and what a forked command keeps).
# The server's last line, on standard error, counts the commands it ran.
# When the server cannot start, COMMAND still runs, starting the program
# itself as SUNLIT_CLI says; SUNLIT_FORK_SERVER_OFF=1 asks for that (to
# compare, or to rule the server out).
set -u
build=$1
shift
if [[ -n ${SUNLIT_FORK_SERVER_OFF:-} ]]; then
  exec "$@"
fi
folder=$(mktemp -d "${TMPDIR:-/tmp}/sunlit-fork-server.XXXXXX")
socket=$folder/socket
"$build/sunlit-fork-server" --serve "$socket" </dev/null >/dev/null 2>"$folder/server.log" &
server=$!
for _ in $(seq 200); do
  [[ -S $socket ]] && break
  kill -0 "$server" 2>/dev/null || break
  sleep 0.05
done
if [[ -S $socket ]]; then
  export SUNLIT_CLI="$build/sunlit-forked" SUNLIT_FORK_SERVER="$socket"
else
  echo "with_fork_server.sh: the fork server did not start; the tests start the program" \
    "themselves:" >&2
  cat "$folder/server.log" >&2
fi
status=0
"$@" || status=$?
kill -TERM "$server" 2>/dev/null
wait "$server" 2>/dev/null
cat "$folder/server.log" >&2
rm -rf "$folder"
exit "$status"
