"""Slurm's commands, wrapped for the farm (docs/farm.md, "On Slurm"):
submit an array of tasks running one command and a job that runs after
the whole array, ask the queue about them, cancel them, and let a task
requeue itself.

Nothing here knows about renders: sunlit.farm.submit (frames and tiles)
and the HDRI survey build their commands and call submit_array(). The
commands are found on PATH (sbatch, squeue, scancel, scontrol); the
cluster is the one they talk to (SLURM_CONF, or the node's own
configuration). Accounting (sacct, slurmdbd) is not needed: a job known
to squeue is queued or running, and one it no longer lists has ended.

No bpy here."""

import os
import re
import shlex
import subprocess
import time

# A command argument that stands for the array element's index; the
# script passes Slurm's variable there.
ARRAY_INDEX = "${SLURM_ARRAY_TASK_ID}"

# squeue's states of a job that has not ended yet (squeue(1), JOB STATE
# CODES); a job in none of them, or not listed, has ended.
ACTIVE_STATES = {"PENDING", "RUNNING", "REQUEUED", "REQUEUE_FED", "REQUEUE_HOLD",
                 "RESIZING", "SUSPENDED", "CONFIGURING", "COMPLETING", "SIGNALING",
                 "STAGE_OUT", "STOPPED", "RESV_DEL_HOLD", "SPECIAL_EXIT"}


class SlurmError(RuntimeError):
    """A Slurm command failed or is missing; the message has its output."""


def run(argv, input_text=None, env=None):
    """stdout of a Slurm command; raises SlurmError with its stderr."""
    try:
        process = subprocess.run(argv, input=input_text, capture_output=True, text=True,
                                 env=env)
    except FileNotFoundError:
        raise SlurmError("%s: not found on PATH (Slurm's client commands, Debian: "
                         "slurm-client)" % argv[0]) from None
    if process.returncode != 0:
        raise SlurmError("%s failed (exit %d): %s" % (" ".join(argv[:2]), process.returncode,
                                                      (process.stderr or process.stdout)
                                                      .strip()))
    return process.stdout


def index_ranges(indices):
    """Slurm's --array text of a set of indices: [0, 1, 2, 5, 7, 8] ->
    '0-2,5,7-8'."""
    indices = sorted(set(int(i) for i in indices))
    if not indices:
        raise ValueError("an array of no task")
    parts, start, last = [], indices[0], indices[0]
    for i in indices[1:] + [None]:
        if i is not None and i == last + 1:
            last = i
            continue
        parts.append(str(start) if start == last else "%d-%d" % (start, last))
        if i is not None:
            start = last = i
    return ",".join(parts)


def resources(partition=None, cpus_per_task=None, mem=None):
    """sbatch options asking for CPUs (and memory only when given); the
    cluster's default partition without `partition`."""
    options = []
    if partition:
        options.append("--partition=%s" % partition)
    if cpus_per_task:
        options.append("--cpus-per-task=%d" % cpus_per_task)
    if mem:
        options.append("--mem=%s" % mem)
    return options


def script(command, env=None, comment=""):
    """A batch script running `command` (argv; ARRAY_INDEX items become
    the element's index) with `env` exported first."""
    lines = ["#!/bin/sh"]
    if comment:
        lines += ["# " + line for line in comment.splitlines()]
    for name, value in sorted((env or {}).items()):
        lines.append("export %s=%s" % (name, shlex.quote(value)))
    words = ['"%s"' % ARRAY_INDEX if word == ARRAY_INDEX else shlex.quote(word)
             for word in command]
    lines.append("exec " + " ".join(words))
    return "\n".join(lines) + "\n"


def sbatch(text, options, env=None):
    """Submit a batch script (its text, given on sbatch's standard input);
    returns the job id."""
    out = run(["sbatch", "--parsable"] + list(options), input_text=text, env=env).strip()
    job = out.splitlines()[-1].split(";")[0] if out else ""
    if not re.fullmatch(r"\d+", job):
        raise SlurmError("sbatch printed no job id: %r" % out)
    return job


def submit_array(name, command, indices, logs, after=None, options=(), retries=0, env=None,
                 chdir=None, after_type="afterany", slurm_env=None):
    """One job array of `indices` each running `command` (argv with
    ARRAY_INDEX where the index goes), then, when `after` (argv) is given,
    one job that starts when every element has ended (`after_type`:
    afterany runs it also when some failed, so that it can say which).

    Each element may be requeued by Slurm (--requeue: its node failed)
    and may requeue itself after a failure (requeue_self); `retries` is
    only recorded here, the command enforces it. Slurm's own messages go
    to `logs`/slurm-<array>_<index>.out and slurm-<job>.out.

    Returns {"array": id or None, "after": id or None, "indices": [...],
    "array_spec": text, "submitted": time}: what slurm.json keeps."""
    os.makedirs(logs, exist_ok=True)
    common = list(options) + ["--requeue"]
    if chdir:
        common.append("--chdir=%s" % chdir)
    record = {"name": name, "array": None, "after": None, "indices": sorted(indices),
              "array_spec": None, "submitted": time.time(), "retries": retries,
              "options": list(options)}
    if indices:
        spec = index_ranges(indices)
        record["array_spec"] = spec
        record["array"] = sbatch(script(command, env, "%s: one array element" % name),
                                 common + ["--job-name=%s" % name, "--array=%s" % spec,
                                           "--open-mode=append",
                                           "--output=%s" % os.path.join(
                                               logs, "slurm-%A_%a.out")], env=slurm_env)
    if after:
        after_options = [o for o in options if not o.startswith("--cpus-per-task")]
        after_options += ["--job-name=%s-after" % name,
                          "--output=%s" % os.path.join(logs, "slurm-%j.out")]
        if chdir:
            after_options.append("--chdir=%s" % chdir)
        if record["array"]:
            after_options += ["--dependency=%s:%s" % (after_type, record["array"]),
                              "--kill-on-invalid-dep=no"]
        record["after"] = sbatch(script(after, env, "%s: after the array" % name),
                                 after_options, env=slurm_env)
    return record


def queue(jobs, env=None):
    """{job id: [(element id, state, reason)]} of the jobs squeue still
    lists (pending elements of an array may show as one '12_[3-5]'); a
    job that has ended is absent."""
    jobs = [str(j) for j in jobs if j]
    if not jobs:
        return {}
    # squeue -j fails on an id that has left the controller's memory
    # (MinJobAge): ask for the user's jobs instead and filter.
    out = run(["squeue", "--noheader", "--me", "--array", "--states=all",
               "--format=%i|%F|%T|%r"], env=env)
    found = {}
    for line in out.splitlines():
        parts = line.strip().split("|")
        if len(parts) != 4:
            continue
        element, array, state, reason = parts
        owner = array if array in jobs else element if element in jobs else None
        if owner is None or state not in ACTIVE_STATES:
            continue
        found.setdefault(owner, []).append((element, state, reason))
    return found


def active(jobs, env=None):
    return bool(queue(jobs, env=env))


def cancel(jobs, env=None):
    """scancel the jobs (whole arrays); returns the ids cancelled."""
    jobs = [str(j) for j in jobs if j]
    if jobs:
        run(["scancel"] + jobs, env=env)
    return jobs


# The first poll of a wait comes this soon; each unchanged answer doubles
# the interval up to poll_s. A job of seconds is seen to end within a
# fraction of a second, and a job of hours costs one squeue per poll_s.
FIRST_POLL_S = 0.25


def wait(jobs, poll_s=2.0, env=None, timeout_s=None, progress=None):
    """Block until squeue lists none of `jobs`; progress(listing) is called
    at each change. Polls after FIRST_POLL_S, doubling while nothing
    changes, at most every poll_s. Returns True, or False after timeout_s."""
    start, last, interval = time.monotonic(), None, min(FIRST_POLL_S, poll_s)
    while True:
        listing = queue(jobs, env=env)
        if not listing:
            return True
        if listing != last:
            if progress is not None:
                progress(listing)
            interval = min(FIRST_POLL_S, poll_s)
        else:
            interval = min(interval * 2.0, poll_s)
        last = listing
        if timeout_s is not None and time.monotonic() - start > timeout_s:
            return False
        time.sleep(interval)


# ---- inside an array element ----

def element():
    """(array job id, index, restarts) of the array element this process
    runs in, or None outside Slurm. restarts: how many times Slurm has
    started it before (SLURM_RESTART_COUNT, after a requeue)."""
    index = os.environ.get("SLURM_ARRAY_TASK_ID")
    if index is None:
        return None
    return (os.environ.get("SLURM_ARRAY_JOB_ID", ""), int(index),
            int(os.environ.get("SLURM_RESTART_COUNT", "0") or 0))


def requeue_self():
    """Put this element back into the queue (scontrol requeue of its own
    job id). Slurm ends the running element with SIGTERM at once: the
    caller ignores SIGTERM around this and exits afterwards. The element
    starts again no sooner than the cluster's cred_expire (slurm.conf
    AuthInfo, 120 s by default), on any node. Returns '' or the reason it
    could not."""
    job = os.environ.get("SLURM_JOB_ID")
    if not job:
        return "not inside a Slurm job"
    try:
        run(["scontrol", "requeue", job])
    except SlurmError as error:
        return str(error)
    return ""
