"""One task of a farm job, as a farm node runs it (docs/farm.md, "The
per-task command"):

    python3 -m sunlit.farm task DIR [INDEX] [--blender PROGRAM]
        [--retries K] [--threads N]

INDEX is the task's number in DIR/job.json (0 .. tasks - 1); without it,
$SUNLIT_FARM_INDEX, else $SLURM_ARRAY_TASK_ID. The task runs in its own
Blender (PROGRAM, as sunlit.farm.local runs it: sunlit.farm.task inside
it, which skips an output already whole), with its output appended to
DIR/logs/task<INDEX>.log, and its state kept in DIR/state/ (sunlit.farm.
state): running, then done, skipped, failed (with the last 'sunlit.farm:'
line of its log as the reason) or cancelled (SIGTERM: scancel, or the
manager stopping it).

Retries: inside a Slurm array element, a failed task requeues itself
(scontrol requeue) while Slurm has restarted it fewer than K times
(SLURM_RESTART_COUNT); a task that Slurm requeued after its node died
counts the same, and one started more than K + 1 times fails at once.
Elsewhere a failure exits 1 and the manager's own retry applies.

--threads N renders on N threads (default: $SLURM_CPUS_PER_TASK when
Slurm gives it, else the scene's setting); pixels do not depend on it.

Fault injection, for the tests only: $SUNLIT_FARM_TEST_FAULTS, a comma-
separated list of INDEX:fail[:N] (the task fails its first N attempts,
every attempt without N, before Blender starts) and INDEX:hold:S (the
task waits S seconds before it starts Blender, so that a test can stop
it mid-run).

Exit status: 0 rendered or skipped, 1 failed, 2 usage, 143 cancelled.

No bpy and no numpy here: this runs in any Python 3, the standard library
only."""

import argparse
import os
import signal
import subprocess
import sys
import time

from . import local, plan, slurm, state
from ..arguments import positive_int

FAULTS_VARIABLE = "SUNLIT_FARM_TEST_FAULTS"
CANCELLED_STATUS = 128 + signal.SIGTERM


def parser():
    p = argparse.ArgumentParser(prog="sunlit farm task",
                                description="Run one task of a farm job (any farm manager).")
    p.add_argument("folder", metavar="DIR")
    p.add_argument("index", nargs="?", type=int, metavar="INDEX")
    p.add_argument("--blender", default="blender", metavar="PROGRAM")
    p.add_argument("--retries", type=int, default=0, metavar="K",
                   help="under Slurm: requeue a failed task while it has run fewer than "
                        "K + 1 times")
    p.add_argument("--threads", type=positive_int, metavar="N")
    return p


def faults(index, text=None):
    """[(kind, value)] injected into task `index` by $SUNLIT_FARM_TEST_FAULTS."""
    text = os.environ.get(FAULTS_VARIABLE, "") if text is None else text
    found = []
    for item in filter(None, (part.strip() for part in text.split(","))):
        fields = item.split(":")
        if len(fields) not in (2, 3) or fields[1] not in ("fail", "hold"):
            raise ValueError("%s: %r is not INDEX:fail[:N] or INDEX:hold:S"
                             % (FAULTS_VARIABLE, item))
        if int(fields[0]) == index:
            value = float(fields[2]) if len(fields) == 3 else None
            found.append((fields[1], value))
    return found


def task_index(args):
    if args.index is not None:
        return args.index
    for name in ("SUNLIT_FARM_INDEX", "SLURM_ARRAY_TASK_ID"):
        if os.environ.get(name, "").strip():
            return int(os.environ[name])
    raise ValueError("no INDEX given, and neither SUNLIT_FARM_INDEX nor "
                     "SLURM_ARRAY_TASK_ID is set")


def describe(task):
    return "task %d (frame %d%s)" % (task["index"], task["frame"], "" if task["tile"] is None
                                     else ", tile %d" % task["tile"])


class Cancelled(Exception):
    pass


class Runner:
    """The task's run, stoppable by SIGTERM at any point."""

    def __init__(self, folder, index, log):
        self.folder, self.index, self.log = folder, index, log
        self.child = None
        self.cancelled = False

    def on_term(self, signum, frame):
        self.cancelled = True
        if self.child is not None and self.child.poll() is None:
            self.child.terminate()
        raise Cancelled()

    def say(self, line):
        with open(self.log, "a") as f:
            f.write(line + "\n")
        print(line, flush=True)

    def hold(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            time.sleep(min(0.2, end - time.monotonic()))

    def blender(self, argv, env):
        with open(self.log, "a") as out:
            self.child = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT,
                                          stdin=subprocess.DEVNULL, env=env)
            try:
                return self.child.wait()
            finally:
                if self.child.poll() is None:  # cancelled while it ran
                    self.child.terminate()
                    try:
                        self.child.wait(timeout=10)
                    except subprocess.TimeoutExpired:
                        self.child.kill()


def threads(args):
    if args.threads:
        return args.threads
    text = os.environ.get("SLURM_CPUS_PER_TASK", "").strip()
    return int(text) if text.isdigit() and int(text) > 0 else None


def run(args):
    folder = os.path.abspath(args.folder)
    job = plan.read(folder)
    items = plan.tasks(job)
    index = task_index(args)
    if not 0 <= index < len(items):
        raise ValueError("task %d: the job has tasks 0 to %d" % (index, len(items) - 1))
    task = items[index]
    what = describe(task)
    injected = faults(index)
    element = slurm.element()
    restarts = element[2] if element else 0
    attempt = restarts + 1
    log = state.log_of(folder, index)
    os.makedirs(os.path.dirname(log), exist_ok=True)
    runner = Runner(folder, index, log)
    job_id = os.environ.get("SLURM_JOB_ID", "")
    started = time.time()
    common = {"attempt": attempt, "job": job_id, "started": started, "frame": task["frame"],
              "tile": task["tile"]}
    runner.say("== %s, attempt %d, on %s%s, %s" % (
        what, attempt, os.uname().nodename, " (Slurm job %s)" % job_id if job_id else "",
        time.strftime("%Y-%m-%dT%H:%M:%S")))
    if element and restarts > args.retries:
        reason = ("%s: run %d times, more than its %d retr%s allow (its node may have "
                  "failed each time); last word before: %s"
                  % (what, attempt, args.retries, "y" if args.retries == 1 else "ies",
                     (state.read(folder, index) or {}).get("reason") or "none"))
        runner.say("sunlit.farm: " + reason)
        state.write(folder, index, "failed", reason=reason, ended=time.time(), **common)
        return 1
    state.write(folder, index, "running", **common)
    previous = signal.signal(signal.SIGTERM, runner.on_term)
    status = None
    try:
        for kind, value in injected:
            if kind == "hold":
                runner.say("sunlit.farm: %s: holding %g s (%s)" % (what, value,
                                                                   FAULTS_VARIABLE))
                runner.hold(value)
        for kind, value in injected:
            if kind == "fail" and (value is None or attempt <= value):
                runner.say("sunlit.farm: %s: failing on purpose, attempt %d (%s)"
                           % (what, attempt, FAULTS_VARIABLE))
                status = 1
        if status is None:
            n = threads(args)
            before = ("import bpy, sunlit.batch as b; b._ensure_engine(); "
                      "bpy.context.scene.sunlit.threads = %d" % n) if n else ""
            argv = local.command(args.blender, job["blend"], [folder, str(index)],
                                 before=before)
            status = runner.blender(argv, local.environment(args.blender))
    except Cancelled:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        reason = "%s: cancelled (SIGTERM) on attempt %d" % (what, attempt)
        runner.say("sunlit.farm: " + reason)
        state.write(folder, index, "cancelled", reason=reason, ended=time.time(), **common)
        return CANCELLED_STATUS
    signal.signal(signal.SIGTERM, previous)
    word = state.last_word(folder, index)
    if status == 0:
        kind = "skipped" if word.endswith("is whole, skipped") else "done"
        state.write(folder, index, kind, reason="", ended=time.time(), **common)
        return 0
    reason = word[len(state.PREFIX):].strip() if word else "%s: exit %d" % (what, status)
    if element and restarts < args.retries:
        # Slurm ends this element with SIGTERM as soon as it is requeued.
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        state.write(folder, index, "failed", reason=reason, retrying=True, ended=time.time(),
                    **common)
        runner.say("sunlit.farm: %s: failed (%s); requeued for attempt %d of %d"
                   % (what, reason, attempt + 1, args.retries + 1))
        why = slurm.requeue_self()
        if why:
            runner.say("sunlit.farm: %s: cannot requeue: %s" % (what, why))
            state.write(folder, index, "failed", reason=reason, ended=time.time(), **common)
        return 1
    state.write(folder, index, "failed", reason=reason, ended=time.time(), **common)
    return 1


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        return run(args)
    except (ValueError, OSError, plan.PlanError) as error:
        print("sunlit.farm: task: %s" % error, file=sys.stderr, flush=True)
        return 2
