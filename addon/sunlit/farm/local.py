"""Run a farm job on this machine, its tasks one after another:

    python3 -m sunlit.farm.local scene.blend --out DIR [--tiles N]
        [--frames A-B] [--samples N] [--blender PROGRAM]

Reads the .blend's image size and frame in a first Blender, which also
analyses the world's sun once (DIR/analysis.json); writes DIR/job.json;
runs each task whose output is not whole yet in its own `blender -b`
(sunlit.farm.task), so a rerun starts Blender only for what is missing;
then merges the tiles of each tiled frame (sunlit.farm.merge: the
`sunlit` executable's `sunlit farm merge`). PROGRAM: a Blender executable
(its name starts with "blender"; default: blender on PATH) or a Python
with the bpy module. Exit status 0 when every task and merge succeeded,
1 otherwise (the failed tasks are named), 2 usage.

No bpy and no numpy here: this is the orchestrating side, the standard
library only."""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

from . import merge, plan, programs
from ..arguments import frame_range, positive_int

ADDON = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENE_LINE = "SUNLIT_FARM_SCENE "


def parser():
    p = argparse.ArgumentParser(prog="sunlit.farm.local", description=__doc__.split("\n")[0])
    p.add_argument("blend")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--tiles", type=positive_int, default=1, metavar="N")
    p.add_argument("--frames", type=frame_range, metavar="A-B")
    p.add_argument("--samples", type=positive_int, metavar="N")
    p.add_argument("--blender", default="blender", metavar="PROGRAM")
    return p


def is_executable(program):
    return os.path.basename(program).startswith("blender")


def environment(program):
    """Debian's Blender takes its Python prefix from the first python3 on
    PATH: its own folder goes first (as tests/blender/run.py does)."""
    env = dict(os.environ)
    if is_executable(program):
        found = shutil.which(program)
        if found:
            folder = os.path.dirname(os.path.realpath(found))
            env["PATH"] = os.pathsep.join([folder] + [p for p in env.get("PATH", "").split(
                os.pathsep) if p and p != folder])
    return env


def command(program, blend, arguments, module="sunlit.farm.task", before=""):
    """The command line running `module`.main(arguments) (sunlit.farm.task
    by default) on `blend`; `before`: Python statements run first. The
    add-on is registered before the .blend is read, so that Blender knows
    the file's render engine (read first, a factory-settings Blender logs
    "Error: Engine 'SUNLIT' not available" in every task's log); it stays
    registered across the read, and its sys.path entry serves the second
    expression too (one interpreter runs both)."""
    register = ("import sys; sys.path.insert(0, %r)\nimport sunlit.batch as b; b._ensure_engine()"
                % ADDON)
    code = "%s\nimport %s as t; t.main(%r)" % (before, module, list(arguments))
    if is_executable(program):
        return [program, "-b", "--factory-startup", "--python-exit-code", "1",
                "--python-expr", register, blend, "--python-expr", code]
    return [program, "-c", "%s\nimport bpy; bpy.ops.wm.open_mainfile(filepath=%r)\n%s"
            % (register, blend, code)]


def child(program, blend, arguments, log, module="sunlit.farm.task"):
    """(exit status, output) of one Blender run; the output goes to `log`."""
    process = subprocess.run(command(program, blend, arguments, module), capture_output=True,
                             text=True, stdin=subprocess.DEVNULL, env=environment(program))
    output = process.stdout + process.stderr
    with open(log, "w") as f:
        f.write(output)
    return process.returncode, output


def run(args, out=sys.stdout):
    """The job; returns (failed [(task index, reason)], timings dict)."""
    blend, folder = os.path.abspath(args.blend), os.path.abspath(args.out)
    logs = os.path.join(folder, "logs")
    os.makedirs(logs, exist_ok=True)
    timings, start = {}, time.monotonic()
    status, output = child(args.blender, blend, [folder, "--prepare"],
                           os.path.join(logs, "prepare.log"))
    facts = [line[len(SCENE_LINE):] for line in output.splitlines()
             if line.startswith(SCENE_LINE)]
    if status != 0 or not facts:
        raise RuntimeError("cannot read %s or analyse its world (exit %d):\n%s"
                           % (blend, status, output[-3000:]))
    facts = json.loads(facts[-1])
    timings["prepare"] = time.monotonic() - start
    job = plan.describe(blend, folder, facts["width"], facts["height"], frames=args.frames,
                        tiles_count=args.tiles, samples=args.samples,
                        frame_current=facts["frame_current"],
                        noise_threshold=facts.get("noise_threshold", 0.0),
                        time_limit_s=facts.get("time_limit_s", 0.0))
    try:
        job["sunlit"] = programs.find_cli()  # the merge's, found before any task runs
    except programs.NotFound:
        if plan.merges(job):
            raise
    plan.write(job)
    failed, rendered, skipped = [], 0, 0
    task_start = time.monotonic()
    items = plan.tasks(job)
    # An output already whole needs no Blender: the task would only read it
    # and say so (a rerun then starts Blenders for the missing tasks only).
    whys = (merge.problems([t["output"] for t in items], job["width"], job["height"], job)
            if job.get("sunlit") else [None] * len(items))
    for task, why in zip(items, whys):
        if why == "":
            skipped += 1
            print("sunlit.farm: task %d: %s is whole, skipped" % (task["index"],
                                                                 task["output"]),
                  file=out, flush=True)
            continue
        status, output = child(args.blender, blend, [folder, str(task["index"])],
                               os.path.join(logs, "task%d.log" % task["index"]))
        if status != 0:
            reason = [line for line in output.splitlines() if line.startswith("sunlit.farm:")]
            failed.append((task["index"], reason[-1] if reason else "exit %d" % status))
            print("sunlit.farm: task %d FAILED: %s" % failed[-1], file=out, flush=True)
        elif "is whole, skipped" in output:
            skipped += 1
        else:
            rendered += 1
    timings["tasks"] = time.monotonic() - task_start
    merge_start = time.monotonic()
    if not failed:
        try:
            merge.merge_job(job, out=out)
        except merge.MergeError as error:
            failed.append(("merge", str(error)))
    timings["merge"] = time.monotonic() - merge_start
    timings["total"] = time.monotonic() - start
    timings.update(rendered=rendered, skipped=skipped)
    print("sunlit.farm: %d task(s) rendered, %d skipped, %d failed; %.2f s"
          % (rendered, skipped, len(failed), timings["total"]), file=out, flush=True)
    return failed, timings


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        failed, _ = run(args)
    except (RuntimeError, plan.PlanError, OSError) as error:  # MergeError, NotFound too
        print("sunlit.farm.local: %s" % error, file=sys.stderr)
        return 1
    if failed:
        print("sunlit.farm.local: failed: %s" % ", ".join("%s (%s)" % item for item in failed),
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
