"""One task of a farm job, inside Blender (docs/farm.md):

    blender -b scene.blend --python-expr \\
        "import sunlit.farm.task; sunlit.farm.task.main()" -- DIR INDEX
    blender -b scene.blend --python-expr \\
        "import sunlit.farm.task; sunlit.farm.task.main()" -- DIR --prepare

INDEX renders task INDEX of DIR/job.json through sunlit.batch's
in-process entry (its frame, border and samples; the Sunlit engine; a
32-bit float OpenEXR) and renames the image to the task's output in DIR.
Blender writes it under a temporary name first (sunlit.batch), so a task
that dies leaves no output, and a task whose output already exists whole
(readable, the job's size) is skipped: a rerun renders only what is
missing. --prepare prints the file's image size and frame as one JSON
line ("SUNLIT_FARM_SCENE {...}") for the planner.

Exit status: 0 rendered or skipped, 1 failed (the message names the task
and frame), 2 usage."""

import json
import os
import sys
import time

import bpy

from .. import batch, native
from . import analysis, plan

SCENE_LINE = "SUNLIT_FARM_SCENE "


def scene_facts(scene=None):
    scene = scene or bpy.context.scene
    render = scene.render
    scale = render.resolution_percentage / 100.0
    return {"width": max(1, int(render.resolution_x * scale)),
            "height": max(1, int(render.resolution_y * scale)),
            "frame_current": scene.frame_current, "frame_start": scene.frame_start,
            "frame_end": scene.frame_end,
            "noise_threshold": scene.sunlit.noise_threshold,
            "time_limit_s": scene.sunlit.time_limit_s}


def problem(path, width, height):
    """Why the image at `path` is not a whole output of the job ('' when it
    is), read with the library (OpenImageIO inside it)."""
    if not os.path.isfile(path):
        return "missing"
    if os.path.getsize(path) == 0:
        return "empty"
    try:
        with native.Image.load(path) as image:
            if (image.width, image.height) != (width, height):
                return "%d x %d, the job's image is %d x %d" % (image.width, image.height,
                                                                width, height)
    except native.SunlitError as error:
        return "unreadable (%s)" % error
    return ""


def run(folder, index, scene=None, out=sys.stdout):
    """Render task `index` of the job in `folder` unless its output is
    whole; returns 'skipped' or 'rendered'. Raises RuntimeError naming the
    task when it fails."""
    scene = scene or bpy.context.scene
    batch._ensure_engine()  # scene.sunlit: the add-on's properties
    job = plan.read(folder)
    items = plan.tasks(job)
    if not 0 <= index < len(items):
        raise RuntimeError("task %d: the job has tasks 0 to %d" % (index, len(items) - 1))
    task = items[index]
    what = "task %d (frame %d%s)" % (index, task["frame"], "" if task["tile"] is None
                                     else ", tile %d" % task["tile"])
    output = task["output"]
    if os.path.exists(output):
        why = problem(output, job["width"], job["height"])
        if not why:
            print("sunlit.farm: %s: %s is whole, skipped" % (what, output), file=out,
                  flush=True)
            return "skipped"
        print("sunlit.farm: %s: %s is %s: rendering it again" % (what, output, why),
              file=out, flush=True)
    facts = scene_facts(scene)
    if (facts["width"], facts["height"]) != (job["width"], job["height"]):
        raise RuntimeError("%s: the file renders %d x %d, the job was planned for %d x %d"
                           % (what, facts["width"], facts["height"], job["width"],
                              job["height"]))
    os.makedirs(os.path.dirname(output), exist_ok=True)
    parts = os.path.join(job["out"], ".parts")
    os.makedirs(parts, exist_ok=True)
    argv = ["--frames", str(task["frame"])]
    if job.get("samples"):
        argv += ["--samples", str(job["samples"])]
    if task["border"] is not None:
        argv += ["--border"] + [repr(float(f)) for f in task["border"]]
    args = batch.parse(argv)
    overrides = batch.Overrides(scene)
    settings = scene.render.image_settings
    start = time.monotonic()
    shared = analysis.load_beside(job)
    try:
        overrides.set(settings, "file_format", "OPEN_EXR")
        overrides.set(settings, "color_depth", "32")
        overrides.set(scene.render, "use_file_extension", True)
        overrides.set(scene.render, "filepath", os.path.join(parts, "task%d_####" % index))
        produced = bpy.path.abspath(scene.render.frame_path(frame=task["frame"]))
        with analysis.shared(shared):
            failed = batch.run(args, scene=scene, out=out)
    finally:
        overrides.restore()
    if failed:
        raise RuntimeError("%s failed: %s" % (what, "; ".join(m for _, m in failed)))
    why = problem(produced, job["width"], job["height"])
    if why:
        raise RuntimeError("%s: the render %s is %s" % (what, produced, why))
    os.replace(produced, output)
    from ..sun import lighting

    print("sunlit.farm: %s: %d detection(s), %d correction(s) computed, shared analysis: %s"
          % (what, lighting.analysis_count(), lighting.correction_count(),
             "used" if shared else "none"), file=out, flush=True)
    print("sunlit.farm: %s rendered in %.2f s -> %s" % (what, time.monotonic() - start,
                                                         output), file=out, flush=True)
    return "rendered"


def _arguments():
    argv = batch.script_args()
    if not argv and not bpy.app.binary_path:  # the bpy module: no '--'
        argv = sys.argv[1:]
    return argv


def main(argv=None):
    argv = _arguments() if argv is None else argv
    if len(argv) == 2 and argv[1] == "--prepare":
        try:
            batch._ensure_engine()  # scene.sunlit, world.sunlit: the add-on's properties
            print(SCENE_LINE + json.dumps(scene_facts()), flush=True)
            saved = analysis.prepare(argv[0])
        except Exception as error:  # noqa: BLE001 - reported, exit 1
            print("sunlit.farm: cannot prepare the job (the scene or its sun analysis): %s" % error, file=sys.stderr,
                  flush=True)
            sys.exit(1)
        if saved:
            print("sunlit.farm: sun analysis saved to %s" % saved, flush=True)
        return
    try:
        folder, index = argv[0], int(argv[1])
        if len(argv) != 2:
            raise ValueError
    except (ValueError, IndexError):
        print("usage: ... -- DIR INDEX | DIR --prepare", file=sys.stderr, flush=True)
        sys.exit(2)
    try:
        run(folder, index)
    except Exception as error:  # noqa: BLE001 - never let Blender exit 0 after a failure
        import traceback

        traceback.print_exc()
        print("sunlit.farm: %s" % error, file=sys.stderr, flush=True)
        sys.exit(1)
