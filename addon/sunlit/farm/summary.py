"""The end of a farm job: merge each tiled frame, then say what the job
produced and what failed and why, in DIR/summary.json.

    python3 -m sunlit.farm finish DIR

(what the job that depends on the array runs: it runs after every task
has ended, failed ones included, so that it can name them). A task is
done when its output reads back whole at the job's size (merge.problem),
whatever its state file says; a task whose output is not whole is failed,
and its reason is, in order: what its state says (failed or cancelled,
with the last 'sunlit.farm:' line of its log), that it stopped without
a word (state 'running' but no longer in the queue: its node died, or it
was killed), that it never ran. A tiled frame is merged only from whole
tiles; the merge names every missing or unusable tile.

summary.json: {"name", "blend", "tasks", "done": count, "failed": [{index,
frame, tile, output, state, attempts, reason}], "merged": [paths],
"merge_failed": [{frame, reason}], "complete": bool, "written": time}.
Exit status 0 when complete, 1 otherwise.

No bpy and no numpy here: the tiles are checked and merged by the
`sunlit` executable (sunlit.farm.merge)."""

import os
import sys
import time

from . import files, merge, plan, state

FILE = "summary.json"


def path_of(folder):
    return os.path.join(folder, FILE)


def task_failure(folder, job, task, running=(), why=None):
    """None when the task's output is whole, else its failure record.
    running: indices the queue still lists (pending, running or being
    requeued), whose state is not final yet. why: the output's problem
    when already checked ('' when whole)."""
    if why is None:
        why = merge.problem(task["output"], job["width"], job["height"], job)
    if not why:
        return None
    index = task["index"]
    record = state.read(folder, index) or {}
    kind = record.get("state")
    word = state.last_word(folder, index)
    if index in running:
        reason = "still in the queue (%s)" % (kind or "queued")
    elif kind in ("failed", "cancelled"):
        reason = record.get("reason") or word or kind
    elif kind == "running":
        reason = ("stopped without a word on %s (its node died, or it was killed); its log's "
                  "last word: %s" % (record.get("host", "?"), word or "none"))
    elif kind in ("done", "skipped"):
        reason = "its output is %s (%s after the task ended)" % (why, task["output"])
    else:
        reason = "it never ran (%s)" % (why if why != "missing" else "no output")
    return {"index": index, "frame": task["frame"], "tile": task["tile"],
            "output": task["output"], "state": kind or "never ran",
            "attempts": record.get("attempt", 0), "reason": reason}


def summarize(folder, merged=None, merge_failed=None, running=()):
    """The job's summary (summary.json's content), from the outputs and
    state files in `folder`."""
    job = plan.read(folder)
    items = plan.tasks(job)
    whys = merge.problems([t["output"] for t in items], job["width"], job["height"], job)
    failed = [f for f in (task_failure(folder, job, t, running, why)
                          for t, why in zip(items, whys)) if f]
    if merged is None:  # not merging now: the merged images already there
        merged, merge_failed = [], []
        frames = plan.merges(job)
        whys = merge.problems([path for _, _, path in frames], job["width"], job["height"],
                              job) if frames else []
        for (frame, _, path), why in zip(frames, whys):
            if why:
                merge_failed.append({"frame": frame, "reason": "not merged: %s" % why})
            else:
                merged.append(path)
    return {"name": job["name"], "blend": job["blend"], "tasks": len(items),
            "done": len(items) - len(failed), "failed": failed, "merged": list(merged),
            "merge_failed": list(merge_failed or []),
            "complete": not failed and not merge_failed, "written": time.time()}


def merge_frames(folder, out=None):
    out = out or sys.stdout
    """Merge every tiled frame of the job that can be; (merged paths,
    [{frame, reason}] of the others)."""
    job = plan.read(folder)
    merged, failed = [], []
    for frame, items, path in plan.merges(job):
        try:
            merge.merge_frame(job, items, path)
        except merge.MergeError as error:
            failed.append({"frame": frame, "reason": str(error)})
            print("sunlit.farm: frame %d not merged: %s" % (frame, error), file=out,
                  flush=True)
            continue
        merged.append(path)
        print("sunlit.farm: merged %d tiles of frame %d -> %s" % (len(items), frame, path),
              file=out, flush=True)
    return merged, failed


def write(folder, summary):
    return files.write_json(path_of(folder), summary)


def task_name(index, frame, tile):
    return "task %d (frame %d%s)" % (index, frame, "" if tile is None else ", tile %d" % tile)


def without_name(reason, name):
    """A reason without the task's name in front (the task's own lines
    start with it)."""
    return reason[len(name) + 2:] if reason.startswith(name + ": ") else reason


def describe_failure(item):
    name = task_name(item["index"], item["frame"], item["tile"])
    return "%s: %s" % (name, without_name(item["reason"], name))


def report(summary, out=None):
    out = out or sys.stdout
    """Print the summary's verdict and every failure, one per line."""
    print("sunlit.farm: %s: %d of %d task(s) done, %d failed%s" % (
        summary["name"], summary["done"], summary["tasks"], len(summary["failed"]),
        ", %d frame(s) merged" % len(summary["merged"]) if summary["merged"] else ""),
        file=out, flush=True)
    for item in summary["failed"]:
        print("sunlit.farm: FAILED %s" % describe_failure(item), file=out, flush=True)
    for item in summary["merge_failed"]:
        print("sunlit.farm: NOT MERGED frame %d: %s" % (item["frame"], item["reason"]),
              file=out, flush=True)


def finish(folder, out=None):
    out = out or sys.stdout
    merged, merge_failed = merge_frames(folder, out=out)
    summary = summarize(folder, merged, merge_failed)
    write(folder, summary)
    report(summary, out=out)
    return summary


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1 or argv[0].startswith("-"):
        print("usage: python3 -m sunlit.farm finish DIR", file=sys.stderr)
        return 2
    try:
        summary = finish(os.path.abspath(argv[0]))
    except (OSError, ValueError, merge.MergeError) as error:
        print("sunlit.farm: finish: %s" % error, file=sys.stderr)
        return 1
    return 0 if summary["complete"] else 1
