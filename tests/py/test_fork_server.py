"""The tests' fork server (tests/fork_server/): a command run through the
stand-in `sunlit-forked` behaves as the `sunlit` program run itself.

The Python tests start `sunlit` hundreds of times through the stand-in, so
everything they conclude rests on it being the program by another road:
the same output, files and exit status; the caller's streams, folder,
environment, umask and limits; signals delivered and deaths reported as
such; a killed stand-in taking its command with it; and the real program
started whenever a fork could not be the same (a loader variable changed,
no server). Each test compares with the real program or observes the
process the command ran in: `sunlit farm` execs SUNLIT_PYTHON, so a shell
script in its place reports the process that the command became.
"""
import os
import resource
import signal
import subprocess
import sys
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _build_folder():
    cli = os.environ.get("SUNLIT_CLI") or os.path.join(ROOT, "build", "sunlit")
    return os.path.dirname(os.path.abspath(cli))


BUILD = _build_folder()
PROGRAM = os.path.join(BUILD, "sunlit")
SERVER = os.path.join(BUILD, "sunlit-fork-server")
STAND_IN = os.path.join(BUILD, "sunlit-forked")

pytestmark = pytest.mark.skipif(
    not (os.access(SERVER, os.X_OK) and os.access(STAND_IN, os.X_OK)),
    reason="no fork server in %s (a build folder has one)" % BUILD)

# What the probe script prints: the process it runs as, what the command
# handed it, then its standard input.
PROBE = """#!/bin/sh
echo "pid $$"
echo "folder $(pwd)"
echo "umask $(umask)"
echo "files $(ulimit -n)"
echo "marker $SUNLIT_TEST_MARKER"
echo "error stream" >&2
cat
"""

# Write their process id, then wait: TERM ends the first with status 3
# (after stopping its sleep, which holds no stream of the test's); the
# second becomes the sleep itself.
TRAPPING_WAITER = """#!/bin/sh
trap 'kill $child; echo caught TERM; exit 3' TERM
sleep 120 </dev/null >/dev/null 2>&1 &
child=$!
echo $$ > "$SUNLIT_TEST_PID_FILE"
wait
"""
SLEEPING_WAITER = """#!/bin/sh
echo $$ > "$SUNLIT_TEST_PID_FILE"
exec sleep 120
"""


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fork-server")
    socket = str(folder / "socket")
    log = open(folder / "server.log", "w+")
    process = subprocess.Popen([SERVER, "--serve", socket], stdin=subprocess.DEVNULL,
                               stdout=subprocess.DEVNULL, stderr=log)
    for _ in range(400):
        if os.path.exists(socket) or process.poll() is not None:
            break
        time.sleep(0.025)
    if not os.path.exists(socket):
        log.seek(0)
        pytest.fail("the fork server did not start: %s" % log.read())
    yield socket
    process.terminate()
    assert process.wait(timeout=60) == 0
    log.seek(0)
    assert "commands" in log.read()


def _script(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    path.chmod(0o755)
    return str(path)


def _environment(server_socket, **extra):
    env = dict(os.environ, SUNLIT_ADDON_DIR=os.path.join(ROOT, "addon"), **extra)
    env.pop("SUNLIT_FORK_SERVER", None)
    if server_socket is not None:
        env["SUNLIT_FORK_SERVER"] = server_socket
    return env


def _run(program, args, env, **options):
    return subprocess.run([program, *args], env=env, capture_output=True, timeout=300, **options)


def _fields(stdout):
    lines = stdout.decode().splitlines()
    return dict(line.split(" ", 1) for line in lines if " " in line), lines


@pytest.mark.parametrize("args", [
    ["--version"],
    ["no-such-command"],
    ["sunpos", "--lat", "48.1", "--lon", "11.6", "--time", "2023-06-21T12:00Z"],
    ["sunpos", "--lat", "91", "--lon", "0", "--time", "2023-06-21T12:00Z"],
], ids=["version", "unknown-command", "sunpos", "sunpos-refused"])
def test_a_command_prints_and_ends_as_the_program_does(server, args):
    env = _environment(server)
    real = _run(PROGRAM, args, env)
    forked = _run(STAND_IN, args, env)
    assert (forked.returncode, forked.stdout, forked.stderr) == \
           (real.returncode, real.stdout, real.stderr)


def test_a_command_writes_and_reads_files_relative_to_the_callers_folder(server, tmp_path):
    env = _environment(server)
    outputs = []
    for program, name in ((PROGRAM, "real"), (STAND_IN, "forked")):
        folder = tmp_path / name
        folder.mkdir()
        sky = ["sky", "-o", "sky.exr", "--sun-elevation", "40", "--sun-azimuth", "120", "--sun",
               "--width", "128", "--threads", "1"]
        made = _run(program, sky, env, cwd=folder)
        assert made.returncode == 0, made.stderr.decode()
        analysed = _run(program, ["analyze", "--json", "sky.exr"], env, cwd=folder)
        assert analysed.returncode == 0, analysed.stderr.decode()
        # The map's own bytes differ in its capDate; its analysis does not.
        outputs.append((made.stdout, analysed.stdout))
    assert outputs[0] == outputs[1]


def _limit_and_mask():
    os.umask(0o027)
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(soft, 200), hard))


def test_the_command_runs_in_a_fork_with_the_callers_streams_folder_environment_and_limits(
        server, tmp_path):
    probe = _script(tmp_path, "probe.sh", PROBE)
    env = _environment(server, SUNLIT_PYTHON=probe, SUNLIT_TEST_MARKER="handed over")
    process = subprocess.Popen([STAND_IN, "farm", "status"], env=env, cwd=tmp_path,
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, preexec_fn=_limit_and_mask)
    stdout, stderr = process.communicate(b"standard input\n", timeout=300)
    assert process.returncode == 0, stderr.decode()
    fields, lines = _fields(stdout)
    assert int(fields["pid"]) != process.pid, "the command ran in the stand-in itself"
    assert fields["folder"] == str(tmp_path)
    assert fields["umask"] == "0027"
    assert fields["files"] == "200"
    assert fields["marker"] == "handed over"
    assert lines[-1] == "standard input"
    assert stderr == b"error stream\n"


@pytest.mark.parametrize("why, extra", [
    ("a loader variable differs", {"LD_BIND_NOT": "1"}),
    ("no server answers", {"SUNLIT_FORK_SERVER": "/nonexistent/socket"}),
])
def test_the_stand_in_runs_the_program_itself_when_a_fork_cannot_be_the_same(
        server, tmp_path, why, extra):
    probe = _script(tmp_path, "probe.sh", PROBE)
    env = _environment(server, SUNLIT_PYTHON=probe, SUNLIT_TEST_MARKER="x")
    env.update(extra)
    process = subprocess.Popen([STAND_IN, "farm", "status"], env=env, stdin=subprocess.PIPE,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    stdout, stderr = process.communicate(b"", timeout=300)
    assert process.returncode == 0, stderr.decode()
    fields, _ = _fields(stdout)
    assert int(fields["pid"]) == process.pid, "%s, yet the command ran in a fork" % why


def _start_waiter(server, tmp_path, text):
    waiter = _script(tmp_path, "waiter.sh", text)
    pid_file = tmp_path / "pid"
    env = _environment(server, SUNLIT_PYTHON=waiter, SUNLIT_TEST_PID_FILE=str(pid_file))
    process = subprocess.Popen([STAND_IN, "farm", "status"], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
    # Waits for the script to be up (a liveness wait with a generous bound,
    # not a verdict on speed).
    for _ in range(12000):
        if pid_file.exists() and pid_file.read_text().strip():
            break
        assert process.poll() is None, process.stderr.read().decode()
        time.sleep(0.01)
    return process, int(pid_file.read_text())


def _gone(pid):
    for _ in range(12000):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.01)
    return False


def test_a_signal_to_the_stand_in_reaches_the_command(server, tmp_path):
    process, command = _start_waiter(server, tmp_path, TRAPPING_WAITER)
    assert command != process.pid
    process.send_signal(signal.SIGTERM)
    stdout, _ = process.communicate(timeout=300)
    assert process.returncode == 3
    assert stdout == b"caught TERM\n"


def test_a_killed_stand_in_takes_its_command_with_it(server, tmp_path):
    process, command = _start_waiter(server, tmp_path, SLEEPING_WAITER)
    process.kill()
    process.communicate(timeout=300)
    assert process.returncode == -signal.SIGKILL
    assert _gone(command), "the command outlived its stand-in"


def _no_core_file():
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def test_a_command_killed_by_a_signal_ends_the_stand_in_by_that_signal(server, tmp_path):
    # SIGABRT, an assertion's death, which no sanitizer runtime catches (the
    # sanitized run preloads one into the shell too; it would catch SEGV).
    crash = _script(tmp_path, "crash.sh", "#!/bin/sh\nkill -ABRT $$\n")
    env = _environment(server, SUNLIT_PYTHON=crash)
    real = _run(PROGRAM, ["farm", "status"], env, preexec_fn=_no_core_file)
    forked = _run(STAND_IN, ["farm", "status"], env, preexec_fn=_no_core_file)
    assert real.returncode == forked.returncode == -signal.SIGABRT


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-v"]))
