"""Run the Blender test scripts under each Blender ("lane") and report.

    python3 tests/blender/run.py --lane blender=blender --lane bpy=VENV/bin/python \
        [--skipped "bpy=why"] [--logs DIR] [--timeout S] tests/blender/test_*.py

A lane is NAME=PROGRAM. A PROGRAM whose name starts with "blender" is the
Blender executable: a script runs as `PROGRAM -b --factory-startup
--python-exit-code 1 -P script`. Any other PROGRAM is a Python with the bpy
module (PyPI's Blender), which runs the script as `PROGRAM script`; there
is no --python-exit-code there, so every script ends with sys.exit(1) on
failure (blender_probe.run does it). Under both, a script fails when its
exit status is not 0 or it runs past --timeout.

Each script's output goes to DIR/<lane>/<script>.log; a failure prints the
log's last lines. The times go to DIR/times.tsv (lane, Blender version,
script, seconds, status). The last line is "blender: N passed, N failed"
over every lane and script; the exit status is 1 when any failed.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import time

TAIL_LINES = 60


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


def lane_env(program):
    """The environment of a lane. Debian's Blender embeds the system Python
    but takes its prefix from the first `python3` on PATH: with another
    Python first (pyenv, a venv) it loses Debian's numpy. Its own folder
    (/usr/bin) goes first on PATH."""
    env = dict(os.environ)
    if os.path.basename(program).startswith("blender"):
        found = shutil.which(program)
        if found:
            folder = os.path.dirname(os.path.realpath(found))
            env["PATH"] = os.pathsep.join([folder] + [p for p in env.get("PATH", "").split(
                os.pathsep) if p and p != folder])
    return env


def run_one(lane, program, script, logs, timeout):
    """(status, seconds): status 'passed', 'failed (exit N)' or 'timed out'."""
    folder = os.path.join(logs, lane)
    os.makedirs(folder, exist_ok=True)
    log = os.path.join(folder, os.path.basename(script) + ".log")
    start = time.monotonic()
    with open(log, "w") as out:
        try:
            process = subprocess.run(command(program, script), stdout=out,
                                     stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                     timeout=timeout, env=lane_env(program))
            status = "passed" if process.returncode == 0 else "failed (exit %d)" % process.returncode
        except subprocess.TimeoutExpired:
            status = "timed out after %d s" % timeout
        except OSError as error:
            status = "failed (%s)" % error
    seconds = time.monotonic() - start
    if status != "passed":
        with open(log, errors="replace") as f:
            lines = f.readlines()
        print("FAILED [%s] %s: %s; the log's last lines (%s):"
              % (lane, os.path.basename(script), status, log))
        sys.stdout.writelines("    " + line for line in lines[-TAIL_LINES:])
    return status, seconds


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--lane", action="append", default=[], metavar="NAME=PROGRAM")
    parser.add_argument("--skipped", action="append", default=[], metavar="NAME=WHY")
    parser.add_argument("--logs", default="blender-tests")
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("scripts", nargs="+")
    args = parser.parse_args(argv)
    lanes = [lane.split("=", 1) for lane in args.lane]
    os.makedirs(args.logs, exist_ok=True)
    rows, passed, failed = [], 0, 0
    for name, program in lanes:
        version = blender_version(program)
        print("== lane %s: Blender %s (%s)" % (name, version, program))
        lane_start = time.monotonic()
        for script in sorted(args.scripts):
            status, seconds = run_one(name, program, script, args.logs, args.timeout)
            print("   %-32s %-12s %6.1f s" % (os.path.basename(script), status.split(" (")[0],
                                               seconds))
            rows.append((name, version, os.path.basename(script), "%.1f" % seconds, status))
            if status == "passed":
                passed += 1
            else:
                failed += 1
        print("   lane %s: %.0f s in all" % (name, time.monotonic() - lane_start))
    with open(os.path.join(args.logs, "times.tsv"), "w") as f:
        f.write("lane\tblender\tscript\tseconds\tstatus\n")
        for row in rows:
            f.write("\t".join(row) + "\n")
    for skipped in args.skipped:
        name, _, why = skipped.partition("=")
        print("!! lane %s SKIPPED: %s" % (name, why))
    print("blender: %d passed, %d failed" % (passed, failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
