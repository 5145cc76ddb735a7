"""A farm job on Slurm, known by its output folder DIR (docs/farm.md, "On
Slurm"):

    sunlit farm submit scene.blend --out DIR [--frames A-B] [--tiles N]
        [--samples N] [--partition P] [--cpus-per-task N] [--mem M]
        [--retries K] [--blender PROGRAM] [--python PROGRAM] [--wait]
    sunlit farm status DIR
    sunlit farm cancel DIR

submit first checks, in seconds, that every program and folder the tasks
need is there (sunlit.farm.preflight: Blender, the add-on, the library,
the `sunlit` executable that merges the tiles, the tasks' Python, DIR and
whether the nodes can see it); then it checks the .blend in a Blender on
this machine (sunlit.farm.check:
engine, camera, the world's HDRI and every BRDF file reachable by the
paths the nodes will open), plans the job (frames, tiles) and, in the same
Blender, analyses the world's sun once. Every problem is reported
together, with exit status 2, and DIR is left untouched. Otherwise it
writes DIR/job.json and DIR/analysis.json, and queues one Slurm job array
of the tasks whose outputs are not whole yet (a resubmission of the same
DIR renders only what is missing), each element running `python3 -m
sunlit.farm task DIR $SLURM_ARRAY_TASK_ID`, and one job after the array
(afterany: it runs when tasks failed too) running `python3 -m sunlit.farm
finish DIR`, which merges the tiles and writes DIR/summary.json. The job
ids go to DIR/slurm.json. --wait blocks until both have ended and exits 1
when a task failed, naming each with its reason.

The paths written into the job (the .blend, DIR, the add-on) are this
machine's absolute paths: the nodes must see the same files at the same
paths (shared storage).

No bpy here."""

import argparse
import json
import os
import shlex
import shutil
import sys
import tempfile

from . import check, files, local, merge, plan, preflight, programs, slurm, state, summary
from ..arguments import frame_range, positive_int

SLURM_FILE = "slurm.json"
# The fields of job.json that decide which task writes which file: a DIR
# planned otherwise is another job.
PLAN_FIELDS = ("blend", "name", "width", "height", "frames", "still_frame", "tiles")


def submit_parser(slurm_options=True):
    if slurm_options:
        p = argparse.ArgumentParser(prog="sunlit farm submit",
                                    description="Check a .blend, then render it on Slurm.")
    else:
        p = argparse.ArgumentParser(prog="sunlit farm plan", description=(
            "Check a .blend and write its job (job.json, analysis.json) for another farm "
            "manager; print the commands to run."))
    p.add_argument("blend")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="the job's folder, on storage every node sees")
    p.add_argument("--frames", type=frame_range, metavar="A-B",
                   help="an animation's frames (default: a still of the file's frame)")
    p.add_argument("--tiles", type=positive_int, default=1, metavar="N",
                   help="split each frame into N border tiles, merged afterwards")
    p.add_argument("--samples", type=positive_int, metavar="N")
    if slurm_options:
        p.add_argument("--partition", metavar="P", help="default: the cluster's default")
        p.add_argument("--cpus-per-task", type=positive_int, metavar="N",
                       help="CPUs of each task (its render threads); default: the cluster's")
        p.add_argument("--mem", metavar="M", help="memory of each task (sbatch --mem); "
                       "default: none asked")
    p.add_argument("--retries", type=int, default=1 if slurm_options else 0, metavar="K",
                   help="under Slurm: run a failed task again up to K times (default 1 for "
                        "submit)")
    p.add_argument("--blender", default="blender", metavar="PROGRAM",
                   help="Blender here and on the nodes (default: blender on PATH)")
    p.add_argument("--python", default=sys.executable, metavar="PROGRAM",
                   help="the nodes' Python 3 (the standard library is enough; default: this "
                        "one)")
    if slurm_options:
        p.add_argument("--wait", action="store_true",
                       help="wait for the job; exit 1 when a task failed")
    return p


def folder_parser(name, text):
    p = argparse.ArgumentParser(prog="sunlit farm %s" % name, description=text)
    p.add_argument("folder", metavar="DIR")
    return p


def read_record(folder):
    """DIR/slurm.json, or None."""
    try:
        with open(os.path.join(folder, SLURM_FILE)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def write_record(folder, record):
    return files.write_json(os.path.join(folder, SLURM_FILE), record)


def job_ids(record):
    return [j for j in ((record or {}).get("array"), (record or {}).get("after")) if j]


def check_scene(args, folder):
    """Run sunlit.farm.check in a Blender on the .blend, into a temporary
    folder: (facts or None, problems, the temporary folder)."""
    scratch = tempfile.mkdtemp(prefix="sunlit-farm-check-")
    log = os.path.join(scratch, "check.log")
    status, output = local.child(args.blender, os.path.abspath(args.blend), [scratch], log,
                                 module="sunlit.farm.check")
    lines = [line[len(check.LINE):] for line in output.splitlines()
             if line.startswith(check.LINE)]
    if not lines:
        return None, ["%s cannot be opened by %s (exit %d): %s" % (
            args.blend, args.blender, status, output.strip()[-1500:] or "no output")], scratch
    result = json.loads(lines[-1])
    return result["facts"], list(result["problems"]), scratch


def plan_job(args, folder, facts):
    """(job, problems)."""
    try:
        job = plan.describe(os.path.abspath(args.blend), folder, facts["width"],
                            facts["height"], frames=args.frames, tiles_count=args.tiles,
                            samples=args.samples, frame_current=facts["frame_current"],
                            noise_threshold=facts.get("noise_threshold", 0.0),
                            time_limit_s=facts.get("time_limit_s", 0.0))
    except plan.PlanError as error:
        return None, [str(error)]
    try:
        before = plan.read(folder)
    except (OSError, ValueError):
        return job, []
    changed = [k for k in PLAN_FIELDS if before.get(k) != job.get(k)]
    if changed:
        return job, ["%s holds another job (its %s differ%s): use another --out, or empty it"
                     % (folder, ", ".join(changed), "s" if len(changed) == 1 else "")]
    return job, []


def pending(job):
    """Indices of the tasks whose output is not whole yet."""
    items = plan.tasks(job)
    whys = merge.problems([t["output"] for t in items], job["width"], job["height"], job)
    return [t["index"] for t, why in zip(items, whys) if why]


def commands(args, folder):
    task = [args.python, "-m", "sunlit.farm", "task", folder, slurm.ARRAY_INDEX,
            "--blender", args.blender] + (["--retries", str(args.retries)] if args.retries
                                          else [])
    after = [args.python, "-m", "sunlit.farm", "finish", folder]
    return task, after


def report_problems(command, what, problems, err):
    print("sunlit farm %s: %s:" % (command, what), file=err)
    for problem in problems:
        print("  - %s" % problem, file=err)


def check_needs(args, folder, err, command, nodes=None):
    """The checks of what every task needs (sunlit.farm.preflight); False,
    with every problem reported, when something is missing."""
    found = preflight.problems(args.blender, args.python, folder,
                               os.path.abspath(args.blend), nodes)
    if found:
        report_problems(command, "the job cannot run; what its tasks need is missing", found,
                        err)
        return False
    return True


def prepare(args, folder, err, command):
    """Check the .blend and plan the job; when nothing is wrong, write
    DIR/job.json and DIR/analysis.json and return the job. Otherwise
    report every problem and return None, DIR untouched."""
    facts, problems, scratch = check_scene(args, folder)
    try:
        job = None
        if facts is not None:
            job, more = plan_job(args, folder, facts)
            problems += more
        if problems:
            report_problems(command, "%s cannot be rendered on the farm" % args.blend,
                            problems, err)
            return None
        # The program that checks and merges the tiles, as found here: the
        # nodes run that same path.
        job["sunlit"] = programs.find_cli()
        os.makedirs(folder, exist_ok=True)
        saved = os.path.join(scratch, "analysis.json")
        target = os.path.join(folder, job["analysis"])
        if os.path.isfile(saved):
            shutil.move(saved, target)
        elif os.path.exists(target):
            os.unlink(target)  # a previous world's: not this job's
        plan.write(job)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return job


def submit(args, out=None, err=None):
    out, err = out or sys.stdout, err or sys.stderr
    folder = os.path.abspath(args.out)
    if not os.path.isfile(args.blend):
        print("sunlit farm submit: %s: no such file" % args.blend, file=err)
        return 2
    if args.retries < 0:
        print("sunlit farm submit: --retries: 0 or more", file=err)
        return 2
    if shutil.which("sbatch") is None:
        print("sunlit farm submit: sbatch is not on PATH (Slurm's client commands; Debian: "
              "slurm-client)", file=err)
        return 1
    if not check_needs(args, folder, err, "submit", nodes=preflight.slurm_nodes()):
        return 2
    previous = read_record(folder)
    if previous and slurm.active(job_ids(previous)):
        print("sunlit farm submit: %s has a job in the queue (Slurm jobs %s): wait for it, "
              "or `sunlit farm cancel %s`" % (folder, ", ".join(job_ids(previous)), folder),
              file=err)
        return 1
    job = prepare(args, folder, err, "submit")
    if job is None:
        return 2
    todo = pending(job)
    for index in todo:
        state.write(folder, index, "queued")
    if os.path.exists(summary.path_of(folder)):
        os.unlink(summary.path_of(folder))  # the previous run's
    task, after = commands(args, folder)
    record = slurm.submit_array(
        "sunlit-%s" % job["name"], task, todo, os.path.join(folder, "logs"), after=after,
        options=slurm.resources(args.partition, args.cpus_per_task, args.mem),
        retries=args.retries, env={"PYTHONPATH": local.ADDON}, chdir=folder)
    record["task_command"] = task
    record["after_command"] = after
    record["previous"] = ((previous or {}).get("previous") or []) + (
        [{k: previous.get(k) for k in ("array", "after", "array_spec", "submitted")}]
        if previous else [])
    write_record(folder, record)
    total = len(plan.tasks(job))
    print("sunlit.farm: submitted %s: %d of %d task(s) (%s) as Slurm job array %s, then "
          "job %s (merge and summary)%s" % (
              folder, len(todo), total, record["array_spec"] or "none left",
              record["array"] or "-", record["after"],
              "; %d already whole" % (total - len(todo)) if total != len(todo) else ""),
          file=out, flush=True)
    if args.wait:
        return wait_for(folder, record, out=out)
    return 0


def final_summary(folder, record):
    """summary.json when the job after the array wrote it for this
    submission, else one made now (that job was cancelled or failed)."""
    path = summary.path_of(folder)
    try:
        if os.path.getmtime(path) >= record.get("submitted", 0) - 1:
            with open(path) as f:
                return json.load(f)
    except (OSError, ValueError):
        pass
    made = summary.summarize(folder)
    summary.write(folder, made)
    return made


def wait_for(folder, record, out=None, poll_s=2.0):
    out = out or sys.stdout
    def progress(listing):
        states = {}
        for elements in listing.values():
            for _, kind, _ in elements:
                states[kind] = states.get(kind, 0) + 1
        print("sunlit.farm: waiting: %s" % ", ".join("%d %s" % (n, k.lower())
                                                  for k, n in sorted(states.items())),
              file=out, flush=True)

    slurm.wait(job_ids(record), poll_s=poll_s, progress=progress)
    result = final_summary(folder, record)
    summary.report(result, out=out)
    return 0 if result["complete"] else 1


def queued_indices(listing, record):
    """{task index: squeue state} of the array's elements still listed."""
    found = {}
    array = record.get("array")
    for element, kind, _ in listing.get(array, []) if array else []:
        head, _, tail = element.partition("_")
        tail = tail.strip("[]")
        for part in tail.split(","):
            part = part.split("%")[0]
            if "-" in part:
                a, b = part.split("-")
                found.update({i: kind for i in range(int(a), int(b) + 1)})
            elif part.isdigit():
                found[int(part)] = kind
    return found


def status(folder, out=None):
    out = out or sys.stdout
    job = plan.read(folder)
    record = read_record(folder) or {}
    listing = slurm.queue(job_ids(record)) if job_ids(record) else {}
    queued = queued_indices(listing, record)
    counts, lines = {}, []
    items = plan.tasks(job)
    whys = merge.problems([t["output"] for t in items], job["width"], job["height"], job)
    for task, why in zip(items, whys):
        index = task["index"]
        whole = not why
        record_state = (state.read(folder, index) or {})
        if index in queued:
            kind = queued[index].lower()
        elif whole:
            kind = "done"
        else:
            kind = record_state.get("state") or "never ran"
            if kind in ("running", "queued"):
                kind = "lost"  # not in the queue, yet not finished
        counts[kind] = counts.get(kind, 0) + 1
        if kind != "done":
            name = summary.task_name(index, task["frame"], task["tile"])
            word = record_state.get("reason") or state.last_word(folder, index)[
                len(state.PREFIX):].strip()
            attempt = record_state.get("attempt")
            lines.append("  %s: %s%s%s" % (
                name, kind, ", attempt %d" % attempt if attempt else "",
                ": %s" % summary.without_name(word, name) if word and kind != "pending"
                else ""))
    after = record.get("after")
    print("sunlit.farm: %s (%s): %s; Slurm array %s, job after it %s %s" % (
        folder, job["name"], ", ".join("%d %s" % (n, k) for k, n in sorted(counts.items())),
        record.get("array") or "-", after or "-",
        "(in the queue)" if after in listing else "(ended)" if after else ""),
        file=out, flush=True)
    for line in lines:
        print(line, file=out, flush=True)
    if listing:
        return 0
    result = final_summary(folder, record) if record else summary.summarize(folder)
    summary.report(result, out=out)
    return 0 if result["complete"] else 1


def plan_main(argv=None):
    """`sunlit farm plan`: the check and the job's files only, for a farm
    manager other than Slurm; prints the per-task and finishing commands."""
    args = submit_parser(slurm_options=False).parse_args(argv)
    folder = os.path.abspath(args.out)
    if not os.path.isfile(args.blend):
        print("sunlit farm plan: %s: no such file" % args.blend, file=sys.stderr)
        return 2
    if not check_needs(args, folder, sys.stderr, "plan"):
        return 2
    job = prepare(args, folder, sys.stderr, "plan")
    if job is None:
        return 2
    count = len(plan.tasks(job))
    task, after = commands(args, folder)
    print("sunlit.farm: planned %s: %d task(s), indices 0 to %d" % (folder, count, count - 1))
    print("environment: PYTHONPATH=%s" % shlex.quote(local.ADDON))
    print("each task:   %s" % " ".join(shlex.quote(w) if w != slurm.ARRAY_INDEX else "INDEX"
                                       for w in task))
    print("after them:  %s" % " ".join(shlex.quote(w) for w in after))
    return 0


def submit_main(argv=None):
    args = submit_parser().parse_args(argv)
    try:
        return submit(args)
    except (slurm.SlurmError, merge.MergeError, programs.NotFound, OSError) as error:
        print("sunlit farm submit: %s" % error, file=sys.stderr)
        return 1


def status_main(argv=None):
    args = folder_parser("status", "The state of a farm job, known by its folder.") \
        .parse_args(argv)
    folder = os.path.abspath(args.folder)
    if not os.path.isfile(os.path.join(folder, plan.JOB_FILE)):
        print("sunlit farm status: %s holds no farm job (no %s)" % (folder, plan.JOB_FILE),
              file=sys.stderr)
        return 2
    try:
        return status(folder)
    except (slurm.SlurmError, merge.MergeError, OSError, ValueError) as error:
        print("sunlit farm status: %s" % error, file=sys.stderr)
        return 1


def cancel_main(argv=None):
    args = folder_parser("cancel", "Cancel a farm job, known by its folder.").parse_args(argv)
    folder = os.path.abspath(args.folder)
    record = read_record(folder)
    if not record:
        print("sunlit farm cancel: %s holds no Slurm job (no %s)" % (folder, SLURM_FILE),
              file=sys.stderr)
        return 2
    try:
        active = [j for j in job_ids(record) if j in slurm.queue(job_ids(record))]
        slurm.cancel(active)
    except slurm.SlurmError as error:
        print("sunlit farm cancel: %s" % error, file=sys.stderr)
        return 1
    print("sunlit.farm: %s: %s" % (folder, "cancelled Slurm job%s %s" % (
        "s" if len(active) > 1 else "", ", ".join(active)) if active
        else "nothing in the queue"), flush=True)
    return 0
