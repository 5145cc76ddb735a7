"""What each task of a job last did, in files beside the job, so that the
job's state is known without the scheduler's accounting (sacct and
slurmdbd are not needed): DIR/state/task<INDEX>.json, written whole under
a temporary name and renamed by whoever changes it (the submitter marks
a task "queued", the task itself "running", then "done", "skipped",
"failed" or "cancelled"), and the task's log DIR/logs/task<INDEX>.log.

A state file holds: index, state, attempt (1 for the first run), host,
job (the scheduler's id of the run, when there is one), started and
ended (seconds since the epoch), reason (why it failed, else '').

No bpy here."""

import json
import os
import socket
import time
from . import files

PREFIX = "sunlit.farm:"
STATES = ("queued", "running", "done", "skipped", "failed", "cancelled")


def path_of(folder, index):
    return os.path.join(folder, "state", "task%d.json" % index)


def log_of(folder, index):
    return os.path.join(folder, "logs", "task%d.log" % index)


def write(folder, index, state, **fields):
    """Replace task `index`'s state file; returns the record written."""
    if state not in STATES:
        raise ValueError("state %r" % state)
    record = {"index": int(index), "state": state, "host": socket.gethostname(),
              "time": time.time()}
    record.update(fields)
    path = path_of(folder, index)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    files.write_json(path, record, indent=None)
    return record


def read(folder, index):
    """Task `index`'s last state, or None when it has none (or a damaged
    one: a state is advice, the outputs are the truth)."""
    try:
        with open(path_of(folder, index)) as f:
            record = json.load(f)
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) else None


def last_word(folder, index):
    """The last line of task `index`'s log that starts with
    'sunlit.farm:' (what the task said last), or ''."""
    try:
        with open(log_of(folder, index), errors="replace") as f:
            lines = [line.rstrip("\n") for line in f if line.startswith(PREFIX)]
    except OSError:
        return ""
    return lines[-1] if lines else ""
