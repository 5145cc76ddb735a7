"""Batch renders of the open .blend with overrides, for scripts and farms:

    blender -b scene.blend --python-expr "import sunlit.batch; sunlit.batch.main()" -- \\
        [--hdri FILE] [--mode OFF|COMPENSATE|RECONSTRUCT] [--samples N] [--frames A-B] \\
        [--border X0 Y0 X1 Y1] [--analysis FILE] [--output PATTERN]

Each frame renders through the Sunlit engine (bpy.ops.render.render with
write_still, the engine forced to SUNLIT) and prints one line; the exit
status is 1 when a frame failed (its line names the frame and the error),
2 for a usage error, 0 otherwise. The overrides change the scene and world
only while the frames render and are put back afterwards, whatever
happens; this module never saves the .blend file.

Not registered with Blender (no classes): it drives the engine and the
sun pipeline (docs/addon.md, "Headless and batch").
"""

import argparse
import json
import math
import os
import sys
import tempfile
import time

import bpy

from . import compat
from .arguments import frame_range, positive_int
from .sun import lighting

ENGINE = "SUNLIT"
MODES = ("OFF", "COMPENSATE", "RECONSTRUCT")  # world.sunlit.mode's items


class BatchError(RuntimeError):
    """An override that cannot be applied to this file (no world, no
    Environment Texture, an HDRI that cannot be read)."""


def _fraction(text):
    value = float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError("%s: a fraction of the frame, 0 to 1" % text)
    return value


def parser():
    p = argparse.ArgumentParser(
        prog="sunlit.batch",
        description="Render the open .blend with the Sunlit engine, with overrides "
                    "(never saved into the file).")
    p.add_argument("--hdri", metavar="FILE",
                   help="panorama shown by the world's Environment Texture instead of its image")
    p.add_argument("--mode", choices=MODES, help="the world's sun correction (world.sunlit.mode)")
    p.add_argument("--samples", type=positive_int, metavar="N", help="samples per pixel")
    p.add_argument("--frames", type=frame_range, metavar="A-B",
                   help="frames to render, inclusive (default: the scene's range and step)")
    p.add_argument("--border", type=_fraction, nargs=4, metavar=("X0", "Y0", "X1", "Y1"),
                   help="render only this region, as fractions of the frame from its "
                        "bottom-left corner (Blender's border); the image keeps its size")
    p.add_argument("--analysis", metavar="FILE",
                   help="write the sun report of each frame's world here (JSON)")
    p.add_argument("--output", metavar="PATTERN",
                   help="output path; #### is the frame number, as Blender's, // the .blend "
                        "file's folder (default: the scene's output path)")
    return p


def parse(argv):
    args = parser().parse_args(argv)
    if args.border is not None:
        x0, y0, x1, y1 = args.border
        if not (x0 < x1 and y0 < y1):
            parser().error("--border: X0 < X1 and Y0 < Y1 are needed")
    return args


def script_args():
    """The arguments after '--' (Blender's own come before it)."""
    return sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []


class Overrides:
    """Applies the overrides to the scene and its world; restore() puts
    every changed value back (attributes set through set(), an image
    replaced, an image data-block this run loaded)."""

    def __init__(self, scene):
        self.scene, self.changed, self.loaded = scene, [], []

    def set(self, owner, name, value):
        self.changed.append((owner, name, getattr(owner, name)))
        setattr(owner, name, value)

    def restore(self):
        for owner, name, value in reversed(self.changed):
            setattr(owner, name, value)
        self.changed.clear()
        for image in self.loaded:
            if image.users == 0:
                bpy.data.images.remove(image)
        self.loaded.clear()

    def apply(self, args):
        scene, render = self.scene, self.scene.render
        self.set(render, "engine", ENGINE)
        if args.samples is not None:
            self.set(scene.sunlit, "samples", args.samples)
        if args.border is not None:
            x0, y0, x1, y1 = args.border
            for name, value in (("use_border", True), ("use_crop_to_border", False),
                                ("border_min_x", x0), ("border_min_y", y0),
                                ("border_max_x", x1), ("border_max_y", y1)):
                self.set(render, name, value)
        if args.output is not None:
            # '//' is Blender's "relative to the .blend file": kept for Blender.
            output = args.output if args.output.startswith("//") else os.path.abspath(args.output)
            self.set(render, "filepath", output)
        if args.mode is not None or args.hdri is not None:
            world = scene.world
            if world is None:
                raise BatchError("scene '%s' has no world for --mode/--hdri" % scene.name)
            if args.mode is not None:
                self.set(world.sunlit, "mode", args.mode)
            if args.hdri is not None:
                self._replace_hdri(world, args.hdri)

    def _replace_hdri(self, world, path):
        nodes = ([n for n in world.node_tree.nodes if n.type == "TEX_ENVIRONMENT"]
                 if compat.world_uses_nodes(world) else [])
        if not nodes:
            raise BatchError("world '%s' has no Environment Texture for --hdri to replace"
                             % world.name)
        path = os.path.abspath(path)
        if not os.path.isfile(path):
            raise BatchError("--hdri %s: no such file" % path)
        before = set(bpy.data.images)
        try:
            image = bpy.data.images.load(path, check_existing=True)
        except RuntimeError as error:
            raise BatchError("--hdri %s: %s" % (path, error)) from error
        if image not in before:
            self.loaded.append(image)
        # The node Sunlit lights the scene with (sun.lighting: the first).
        self.set(nodes[0], "image", image)


def _json_ready(value):
    """The sun report as JSON types (numpy scalars and tuples inside)."""
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if hasattr(value, "tolist"):
        return _json_ready(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _analysis(scene, frame):
    world = scene.world
    entry = {"frame": frame, "world": world.name if world else None}
    try:
        result = lighting.world_lighting(world)
    except RuntimeError as error:  # WorldHdriError and the library's errors
        entry["error"] = str(error)
        return entry
    entry.update(_json_ready(result.summary))
    entry["warnings"] = list(result.warnings)
    return entry


def _ensure_engine():
    """Register the add-on when the engine is not (a Blender started with
    --factory-startup, or a script that imported this module itself)."""
    if _engine_registered():
        return
    import addon_utils

    package = __name__.rpartition(".")[0]  # 'sunlit', or bl_ext.<repository>.sunlit
    addon_utils.enable(package, default_set=False)
    if not _engine_registered():
        raise BatchError("the Sunlit engine is not registered: enable the add-on "
                         "(./build.sh installs and enables it)")


def _engine_registered():
    return any(getattr(cls, "bl_idname", None) == ENGINE and getattr(cls, "is_registered", False)
               for cls in bpy.types.RenderEngine.__subclasses__())


def _render_frame(scene, frame):
    """Render one frame to its output path; returns the path written.
    Raises RuntimeError with the engine's or Blender's message.

    Blender writes the image under a temporary name beside the output,
    which is read back and only then renamed over it: Blender writes in
    place, and its OpenEXR writer on a full disk prints an error, says
    "Saved" and leaves a cut file. So a failed write keeps the frame's
    earlier file as it was."""
    scene.frame_set(frame)
    # A still render writes to render.filepath as it is (#### kept), so the
    # frame's own path goes there for the call, as -a would name it.
    pattern = scene.render.filepath
    path = bpy.path.abspath(scene.render.frame_path(frame=frame))
    folder, name = os.path.split(path)
    if not os.path.isdir(folder):
        try:
            os.makedirs(folder, exist_ok=True)  # as Blender does for its outputs
        except OSError as error:
            raise RuntimeError("cannot create the folder of %s (%s)"
                               % (path, error.strerror or error)) from error
    temporary = os.path.join(folder, ".sunlit-%d-%s" % (os.getpid(), name))
    scene.render.filepath = temporary
    try:
        try:
            bpy.ops.render.render(write_still=True, scene=scene.name)
        finally:
            scene.render.filepath = pattern
        if not os.path.exists(temporary):
            raise RuntimeError("nothing was written to %s (the render failed; see the "
                               "messages above)" % path)
        problem = _unreadable(temporary)
        if problem:
            raise RuntimeError("%s was not written whole (%s; is the disk full?); an earlier "
                               "file there is unchanged" % (path, problem))
        try:
            os.replace(temporary, path)
        except OSError as error:
            raise RuntimeError("cannot rename the frame to %s (%s)"
                               % (path, error.strerror or error)) from error
    finally:
        if os.path.lexists(temporary):
            os.unlink(temporary)
    return path


def _unreadable(path):
    """Why the image file at `path` cannot be read back whole ('' when it
    can, or when its format is one the library does not read)."""
    from . import native

    if os.path.getsize(path) == 0:
        return "it is empty"
    try:
        with native.Image.load(path):
            return ""
    except native.SunlitError as error:
        return "" if error.status == "SUNLIT_ERROR_UNSUPPORTED" else str(error)


def run(args, scene=None, out=sys.stdout):
    """Render the frames with the overrides; returns the failed frames as
    [(frame, message)]. Raises BatchError before any frame when an
    override cannot be applied."""
    scene = scene or bpy.context.scene
    _ensure_engine()
    # The scene's range steps as `blender -a` does; --frames renders each.
    first, last = args.frames or (scene.frame_start, scene.frame_end)
    step = 1 if args.frames else max(1, scene.frame_step)
    overrides = Overrides(scene)
    failed, analyses = [], []
    frame_before = scene.frame_current
    try:
        overrides.apply(args)
        for frame in range(first, last + 1, step):
            start = time.monotonic()
            if args.analysis:
                scene.frame_set(frame)
                analyses.append(_analysis(scene, frame))
            try:
                path = _render_frame(scene, frame)
            except RuntimeError as error:
                message = str(error).strip().replace("\n", "; ")
                failed.append((frame, message))
                print("sunlit.batch: frame %d FAILED after %.2f s: %s"
                      % (frame, time.monotonic() - start, message), file=out, flush=True)
                continue
            print("sunlit.batch: frame %d: %d samples, %dx%d, %.2f s -> %s"
                  % (frame, scene.sunlit.samples, scene.render.resolution_x
                     * scene.render.resolution_percentage // 100, scene.render.resolution_y
                     * scene.render.resolution_percentage // 100,
                     time.monotonic() - start, path), file=out, flush=True)
    finally:
        overrides.restore()
        scene.frame_set(frame_before)
        if args.analysis:
            _write_json(args.analysis, analyses)
    return failed


def _write_json(path, frames):
    """The sun reports, written whole under a temporary name beside `path`,
    then renamed over it; on any failure the temporary is removed, an
    existing file is left as it was, and BatchError names the file."""
    path = os.path.abspath(path)
    text = json.dumps({"frames": frames}, indent=1) + "\n"
    partial = None
    try:
        handle, partial = tempfile.mkstemp(prefix=".sunlit-", suffix=".json",
                                           dir=os.path.dirname(path))
        with os.fdopen(handle, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(partial, path)
        partial = None
    except OSError as error:
        raise BatchError("--analysis %s: cannot write it (%s); an earlier file there is "
                         "unchanged" % (path, error.strerror or error)) from error
    finally:
        if partial is not None and os.path.lexists(partial):
            os.unlink(partial)


def main(argv=None):
    """Entry point for --python-expr; argv: the arguments after '--'."""
    args = parse(script_args() if argv is None else argv)  # usage errors exit 2
    try:
        failed = run(args)
    except BatchError as error:
        print("sunlit.batch: %s" % error, file=sys.stderr, flush=True)
        sys.exit(1)
    except Exception as error:  # never let Blender exit 0 after a crash here
        import traceback

        traceback.print_exc()
        print("sunlit.batch: %s" % error, file=sys.stderr, flush=True)
        sys.exit(1)
    if failed:
        print("sunlit.batch: %d frame(s) failed: %s" % (len(failed), ", ".join(
            "frame %d (%s)" % item for item in failed)), file=sys.stderr, flush=True)
        sys.exit(1)
