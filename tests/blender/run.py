"""Run the Blender test scripts under each Blender ("lane") and report.

    python3 tests/blender/run.py --lane blender=blender --lane bpy=VENV/bin/python \
        [--skipped "bpy=why"] [--logs DIR] [--timeout S] [--parallel] \
        tests/blender/test_*.py

A lane is NAME=PROGRAM. A PROGRAM whose name starts with "blender" is the
Blender executable: a script runs as `PROGRAM -b --factory-startup
--python-exit-code 1 -P script`. Any other PROGRAM is a Python with the bpy
module (PyPI's Blender), which runs the script as `PROGRAM script`; there
is no --python-exit-code there, so every script ends with sys.exit(1) on
failure (blender_probe.run does it). Under both, a script fails when its
exit status is not 0 or it runs past --timeout.

Most scripts of a lane run one after another in one process of it
(shared_process.py: each on the factory settings, its modules imported
afresh), which saves Blender's start and the add-on's load per script. A
script that installs the add-on, judges exit codes or runs Blender batch
or farm commands says so with a module-level OWN_PROCESS = "why" and keeps
a process of its own. A script whose checks do not depend on the lane's
Blender (the farm's local runner, say) says why with LANE_INDEPENDENT =
"why" and runs under one lane only, bpy when it is there, else the first
(the run's last lines name it); a script may keep some checks for that
lane alone (blender_probe.lane_independent_checks, SUNLIT_TEST_LANE_
INDEPENDENT=1 in that lane's environment). --parallel runs the lanes at the
same time.

Each script's output goes to DIR/<lane>/<script>.log (a shared process's
own to DIR/<lane>/shared-N.log). The times go to DIR/times.tsv (lane,
Blender version, script, seconds, CPU seconds, status, process): the CPU
seconds are the script's processor time, Cycles' and the library's threads
and the children it waited for (not a Slurm cluster's tasks, which run under
its slurmd), the figure a shared machine does not inflate. At the end come
the failures with their logs' last lines, each lane's slowest scripts by CPU
seconds, every
check a script skipped (its "SKIPPED: what: why" lines, blender_probe.
skipped) and every lane skipped (--skipped), and last "blender: N passed,
N failed" over every lane and script; the exit status is 1 when any failed.
"""

import argparse
import collections
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

TAIL_LINES = 60
HERE = os.path.dirname(os.path.abspath(__file__))
SHARED_PROCESS = os.path.join(HERE, "shared_process.py")
# A script that needs a process of its own says why at module level.
OWN_PROCESS = re.compile(r"""^OWN_PROCESS = ["'](.+)["']""", re.M)
# A script whose checks do not depend on the Blender that runs it says why at
# module level, and runs under one lane only (lane_independent_lane).
LANE_INDEPENDENT = re.compile(r"""^LANE_INDEPENDENT = ["'](.+)["']""", re.M)
# The lane that runs those scripts, and the checks a script keeps for one
# lane (blender_probe.lane_independent_checks): the Blender artists run
# today when it is there.
LANE_INDEPENDENT_PREFERRED = "bpy"
# A script's line of times.tsv, its fields as printed there.
Row = collections.namedtuple("Row", "lane blender script seconds cpu_seconds status process")
# What blender_probe.skipped prints: a check not made, and why.
SKIPPED = re.compile(r"^SKIPPED: (.*)$")


def command(program, script):
    if os.path.basename(program).startswith("blender"):
        return [program, "-b", "--factory-startup", "--python-exit-code", "1", "-P", script]
    return [program, script]


def blender_version(program):
    """'3.4.1' or '5.0.1': asked of the lane itself."""
    expr = "import bpy; print('BLENDER_VERSION=' + bpy.app.version_string)"
    if os.path.basename(program).startswith("blender"):
        argv = [program, "-b", "--factory-startup", "--python-expr", expr]
    else:
        argv = [program, "-c", expr]
    try:
        out = subprocess.run(argv, capture_output=True, text=True, timeout=120,
                             env=lane_env(program)).stdout
    except (OSError, subprocess.TimeoutExpired) as error:
        return "unavailable (%s)" % error
    found = re.search(r"BLENDER_VERSION=(\S+)", out)
    return found.group(1) if found else "unknown"


def lane_independent_lane(lanes):
    """The lane name that runs what does not depend on the lane's Blender:
    LANE_INDEPENDENT_PREFERRED when it is one of `lanes`, else the first."""
    names = [name for name, _ in lanes]
    return LANE_INDEPENDENT_PREFERRED if LANE_INDEPENDENT_PREFERRED in names else names[0]


def lane_env(program, lane_independent=False):
    """The environment of a lane. Debian's Blender embeds the system Python
    but takes its prefix from the first `python3` on PATH: with another
    Python first (pyenv, a venv) it loses Debian's numpy. Its own folder
    (/usr/bin) goes first on PATH. SUNLIT_TEST_LANE_INDEPENDENT=1 in the one
    lane that makes the lane-independent checks (blender_probe)."""
    env = dict(os.environ)
    env.pop("SUNLIT_TEST_LANE_INDEPENDENT", None)
    if lane_independent:
        env["SUNLIT_TEST_LANE_INDEPENDENT"] = "1"
    if os.path.basename(program).startswith("blender"):
        found = shutil.which(program)
        if found:
            folder = os.path.dirname(os.path.realpath(found))
            env["PATH"] = os.pathsep.join([folder] + [p for p in env.get("PATH", "").split(
                os.pathsep) if p and p != folder])
    return env


def log_path(logs, lane, script):
    return os.path.join(logs, lane, os.path.basename(script) + ".log")


def print_tail(lane, script, status, logs):
    log = log_path(logs, lane, script)
    try:
        with open(log, errors="replace") as f:
            lines = f.readlines()
    except OSError:
        lines = []
    print("FAILED [%s] %s: %s; the log's last lines (%s):"
          % (lane, os.path.basename(script), status, log))
    sys.stdout.writelines("    " + line for line in lines[-TAIL_LINES:])


def run_one(lane, program, script, logs, timeout, lane_independent=False):
    """(status, seconds, cpu_seconds): status 'passed', 'failed (exit N)' or
    'timed out'. The process is reaped with os.wait4, whose resource usage
    is that process's and its waited-for children's alone (the lanes run in
    threads of this one process, so RUSAGE_CHILDREN would mix them)."""
    folder = os.path.join(logs, lane)
    os.makedirs(folder, exist_ok=True)
    start = time.monotonic()
    with open(log_path(logs, lane, script), "w") as out:
        try:
            process = subprocess.Popen(command(program, script), stdout=out,
                                       stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                       env=lane_env(program, lane_independent))
        except OSError as error:
            return "failed (%s)" % error, time.monotonic() - start, 0.0
        while True:
            pid, wait_status, usage = os.wait4(process.pid, os.WNOHANG)
            if pid:
                process.returncode = os.waitstatus_to_exitcode(wait_status)
                cpu = usage.ru_utime + usage.ru_stime
                break
            if time.monotonic() - start > timeout:
                process.kill()
                _, _, usage = os.wait4(process.pid, 0)
                process.returncode = -signal.SIGKILL
                return ("timed out after %d s" % timeout, time.monotonic() - start,
                        usage.ru_utime + usage.ru_stime)
            time.sleep(0.1)
    status = "passed" if process.returncode == 0 else "failed (exit %d)" % process.returncode
    return status, time.monotonic() - start, cpu


def module_says(pattern, script):
    """What `script` says at module level in `pattern`'s assignment ('' when
    it says nothing)."""
    with open(script, errors="replace") as f:
        found = pattern.search(f.read())
    return found.group(1) if found else ""


def own_process(script):
    """Why `script` needs a Blender process of its own ('' when it does not):
    its module-level OWN_PROCESS = "why"."""
    return module_says(OWN_PROCESS, script)


def run_shared(lane, program, scripts, logs, timeout, lane_independent=False):
    """Run `scripts` one after another in one process of the lane
    (shared_process.py); yields (script, status, seconds, cpu_seconds) as
    each ends. A
    script past `timeout` is stopped with its process; when the process
    ends early, the script it was running fails, and a new process runs
    the rest."""
    folder = os.path.join(logs, lane)
    os.makedirs(folder, exist_ok=True)
    by_name = {os.path.basename(s): s for s in scripts}
    remaining = list(scripts)
    attempt = 0
    while remaining:
        attempt += 1
        results = os.path.join(folder, "shared-%d.jsonl" % attempt)
        open(results, "w").close()
        if os.path.basename(program).startswith("blender"):
            argv = command(program, SHARED_PROCESS) + ["--"]
        else:
            argv = [program, SHARED_PROCESS]
        argv += [results, folder] + remaining
        with open(os.path.join(folder, "shared-%d.log" % attempt), "w") as out:
            process = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT,
                                       stdin=subprocess.DEVNULL,
                                       env=lane_env(program, lane_independent),
                                       start_new_session=True)
        current, started, done, offset = None, None, set(), 0
        while True:
            exited = process.poll() is not None
            with open(results) as f:
                f.seek(offset)
                text = f.read()
            complete = text[:text.rfind("\n") + 1]
            offset += len(complete)
            for line in complete.splitlines():
                entry = json.loads(line)
                if "start" in entry:
                    current, started = entry["start"], time.monotonic()
                else:
                    done.add(entry["script"])
                    current = None
                    yield (by_name[entry["script"]], entry["status"], entry["seconds"],
                           entry["cpu_seconds"])
            if current and time.monotonic() - started > timeout:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
                done.add(current)
                yield by_name[current], "timed out after %d s" % timeout, timeout, 0.0
                current = None
                break
            if exited:
                if current:
                    done.add(current)
                    yield (by_name[current], "failed (the shared process ended with %s)"
                           % process.returncode, time.monotonic() - started, 0.0)
                elif not done:
                    for script in remaining:
                        yield script, "failed (the shared process ended with %s before " \
                            "its first script; %s)" % (process.returncode, out.name), 0.0, 0.0
                    return
                elif process.returncode != 0 and len(done) == len(remaining):
                    # Every script ended, then the process failed on its way
                    # out (with a process of its own, the last script would
                    # have failed so): a failure of its own, its log shared-N.log.
                    yield "shared-%d" % attempt, "failed (the shared process exited %s " \
                        "after its last script)" % process.returncode, 0.0, 0.0
                break
            time.sleep(0.2)
        remaining = [s for s in remaining if os.path.basename(s) not in done]


def run_lane(name, program, scripts, args, say, independent_lane):
    """Every script under one lane: those with OWN_PROCESS each in its own
    process, the rest in one shared process; a LANE_INDEPENDENT script only
    when this lane is `independent_lane`. Returns the rows of times.tsv."""
    version = blender_version(program)
    say("== lane %s: Blender %s (%s)" % (name, version, program))
    start = time.monotonic()
    lane_independent = name == independent_lane
    if not lane_independent:
        scripts = [s for s in scripts if not module_says(LANE_INDEPENDENT, s)]
    own = [s for s in scripts if own_process(s)]
    shared = [s for s in scripts if not own_process(s)]
    rows = []

    def record(script, status, seconds, cpu, kind):
        say("   %-32s %-12s %6.1f s %6.1f s CPU  %s" % (
            os.path.basename(script), status.split(" (")[0], seconds, cpu, kind))
        rows.append(Row(name, version, os.path.basename(script), "%.1f" % seconds,
                        "%.1f" % cpu, status, kind))

    for script, status, seconds, cpu in run_shared(name, program, shared, args.logs,
                                                   args.timeout, lane_independent):
        record(script, status, seconds, cpu, "shared")
    for script in own:
        status, seconds, cpu = run_one(name, program, script, args.logs, args.timeout,
                                       lane_independent)
        record(script, status, seconds, cpu, "own process")
    say("   lane %s: %.0f s in all, %.0f s CPU (%d scripts in one shared process, %d in "
        "their own)" % (name, time.monotonic() - start, sum(float(r.cpu_seconds) for r in rows),
                        len(shared), len(own)))
    return rows


def skip_lines(logs, lane, script):
    """The SKIPPED: lines a script printed (blender_probe.skipped)."""
    try:
        with open(log_path(logs, lane, script), errors="replace") as f:
            return [m.group(1) for m in map(SKIPPED.match, f) if m]
    except OSError:
        return []


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--lane", action="append", default=[], metavar="NAME=PROGRAM")
    parser.add_argument("--skipped", action="append", default=[], metavar="NAME=WHY")
    parser.add_argument("--logs", default="blender-tests")
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--parallel", action="store_true",
                        help="run the lanes at the same time (output lines tagged by lane)")
    parser.add_argument("--slowest", type=int, default=5, metavar="N",
                        help="list each lane's N slowest scripts at the end")
    parser.add_argument("scripts", nargs="+")
    args = parser.parse_args(argv)
    lanes = [lane.split("=", 1) for lane in args.lane]
    scripts = sorted(args.scripts)
    os.makedirs(args.logs, exist_ok=True)
    lock = threading.Lock()

    def sayer(tag):
        def say(line):
            with lock:
                print(tag + line, flush=True)
        return say

    rows_by_lane = {}
    independent = lane_independent_lane(lanes) if lanes else ""
    if args.parallel and len(lanes) > 1:
        threads = []
        for name, program in lanes:
            def work(name=name, program=program):
                rows_by_lane[name] = run_lane(name, program, scripts, args,
                                              sayer("[%s] " % name), independent)
            threads.append(threading.Thread(target=work))
            threads[-1].start()
        for thread in threads:
            thread.join()
    else:
        for name, program in lanes:
            rows_by_lane[name] = run_lane(name, program, scripts, args, sayer(""), independent)
    rows = [row for name, _ in lanes for row in rows_by_lane.get(name, [])]
    with open(os.path.join(args.logs, "times.tsv"), "w") as f:
        f.write("\t".join(Row._fields) + "\n")
        for row in rows:
            f.write("\t".join(row) + "\n")
    failed = [row for row in rows if row.status != "passed"]
    for row in failed:
        print_tail(row.lane, row.script, row.status, args.logs)
    for name, _ in lanes:
        lane_rows = sorted(rows_by_lane.get(name, []), key=lambda r: -float(r.cpu_seconds))
        print("slowest under lane %s: %s" % (name, ", ".join(
            "%s %s s CPU (%s s)" % (r.script, r.cpu_seconds, r.seconds)
            for r in lane_rows[:args.slowest])))
    for row in rows:
        for line in skip_lines(args.logs, row.lane, row.script):
            print("!! [%s] %s SKIPPED: %s" % (row.lane, row.script, line))
    for script in scripts:
        why = module_says(LANE_INDEPENDENT, script)
        if why and len(lanes) > 1:
            print("!! %s runs under lane %s only: %s" % (os.path.basename(script), independent,
                                                         why))
    for skipped in args.skipped:
        name, _, why = skipped.partition("=")
        print("!! lane %s SKIPPED: %s" % (name, why))
    print("blender: %d passed, %d failed" % (len(rows) - len(failed), len(failed)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
