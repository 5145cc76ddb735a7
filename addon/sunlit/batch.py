"""Batch renders of a .blend with overrides, for scripts and farms:

    blender -b scene.blend --python-expr "import sunlit.batch; sunlit.batch.main()" -- \\
        [--hdri FILE] [--mode OFF|COMPENSATE|RECONSTRUCT] [--samples N] \\
        [--frames A-B] [--animation] [--border X0 Y0 X1 Y1] [--analysis FILE] \\
        [--output PATTERN]
    PYTHONPATH=ADDONS python -m sunlit.batch scene.blend [the same options]

The second form is for a Python with Blender's bpy module (PyPI's bpy),
which has no command line of its own: ADDONS is the folder that holds the
add-on's folder `sunlit` (the user's add-ons folder build.sh installs
into, or the source tree's addon/).

Without --frames or --animation the scene's current frame renders, a still
as `blender -f` renders it; --animation renders the scene's range by its
step, as `blender -a`; --frames A-B renders A to B (with --animation, by
the scene's step). The first line says what will render: the frames, the
image size, the samples and the output pattern.

Each frame renders through the Sunlit engine (bpy.ops.render.render, the
engine forced to SUNLIT), is saved under a hidden temporary name beside
its output, read back and renamed over the output, and prints one line
naming the output; the exit status is 1 when a frame failed (its line
names the frame and the error), 2 for a usage error, 0 otherwise. The
overrides change the scene and world only while the frames render and are
put back afterwards, whatever happens; this module never saves the .blend
file.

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

try:
    import bpy
except ImportError:
    if __name__ != "__main__":
        raise
    # python -m sunlit.batch under a Python without Blender's module.
    sys.exit("sunlit.batch: this Python (%s) has no bpy module: run it with the Python that "
             "has PyPI's bpy, or as blender -b FILE --python-expr \"import sunlit.batch; "
             "sunlit.batch.main()\" -- ..." % sys.executable)

from . import compat
from .arguments import frame_range, positive_int
from .engine import reported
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
        description="Render a .blend with the Sunlit engine, with overrides (never saved "
                    "into the file): the scene's current frame, or with --animation its "
                    "frame range, as blender -f and -a do.")
    p.add_argument("blend", nargs="?", metavar="FILE.blend",
                   help="the .blend to open first: needed with python -m sunlit.batch "
                        "under the bpy module; blender -b FILE opens it itself")
    p.add_argument("--hdri", metavar="FILE",
                   help="panorama shown by the world's Environment Texture instead of its image")
    p.add_argument("--mode", choices=MODES, help="the world's sun correction (world.sunlit.mode)")
    p.add_argument("--samples", type=positive_int, metavar="N", help="samples per pixel")
    p.add_argument("--frames", type=frame_range, metavar="A-B",
                   help="frames to render, inclusive, every one ('A': that frame); with "
                        "--animation, by the scene's frame step (default: the scene's "
                        "current frame)")
    p.add_argument("--animation", action="store_true",
                   help="render the scene's frame range by its step, as blender -a "
                        "(or the range --frames gives)")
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
    module = sys.modules.get(package)
    if module is not None and not hasattr(module, "__time__"):
        # Imported before Blender loaded it as an add-on (python -m
        # sunlit.batch, a script's import): addon_utils compares __time__,
        # which it sets when it imports an add-on, with the file's time and
        # otherwise reloads the package, printing "module changed on disk".
        module.__time__ = os.path.getmtime(module.__file__)
    addon_utils.enable(package, default_set=False)
    if not _engine_registered():
        raise BatchError("the Sunlit engine is not registered: enable the add-on "
                         "(./build.sh installs and enables it)")


def _engine_registered():
    return any(getattr(cls, "bl_idname", None) == ENGINE and getattr(cls, "is_registered", False)
               for cls in bpy.types.RenderEngine.__subclasses__())


def _render_frame(scene, frame):
    """Render one frame and save it to its output path; returns the path
    written. Raises RuntimeError with the engine's or Blender's message.

    The image is saved under a temporary name beside the output, read back
    and only then renamed over it: Blender writes in place, and its OpenEXR
    writer on a full disk says nothing wrong and leaves a cut file. So a
    failed write keeps the frame's earlier file as it was. The render does
    not write itself (write_still=False): Blender would print "Saved:" with
    the temporary name. The Render Result is saved as Blender's Save As
    Render does (Image.save_render: the scene's file format, colour
    management and, for multilayer OpenEXR, every pass), which prints
    nothing; the frame's line below names the output."""
    scene.frame_set(frame)
    path = bpy.path.abspath(scene.render.frame_path(frame=frame))
    folder, name = os.path.split(path)
    if not os.path.isdir(folder):
        try:
            os.makedirs(folder, exist_ok=True)  # as Blender does for its outputs
        except OSError as error:
            raise RuntimeError("cannot create the folder of %s (%s)"
                               % (path, error.strerror or error)) from error
    temporary = os.path.join(folder, ".sunlit-%d-%s" % (os.getpid(), name))
    try:
        bpy.ops.render.render(write_still=False, scene=scene.name)
        result = bpy.data.images.get("Render Result")
        if result is None:  # has_data is False until an editor asks for its pixels
            raise RuntimeError("the render of %s produced no image (see the messages above)"
                               % path)
        try:
            result.save_render(temporary, scene=scene)
        except RuntimeError as error:
            raise RuntimeError("cannot save %s (%s)" % (path, str(error).strip())) from error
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


def frames_to_render(args, scene):
    """The frame numbers the arguments ask for, in order: as blender -f
    renders one frame (the scene's current one without --frames) and -a
    the scene's range by its frame step (--animation; with --frames that
    range instead of the scene's)."""
    if args.animation:
        first, last = args.frames or (scene.frame_start, scene.frame_end)
        return list(range(first, last + 1, max(1, scene.frame_step)))
    if args.frames:
        first, last = args.frames
        return list(range(first, last + 1))
    return [scene.frame_current]


def _size(scene):
    render = scene.render
    return (render.resolution_x * render.resolution_percentage // 100,
            render.resolution_y * render.resolution_percentage // 100)


def _frames_text(frames, args, scene):
    if len(frames) == 1 and not args.frames and not args.animation:
        return ("frame %d (the scene's current frame; --animation renders its frames %d-%d)"
                % (frames[0], scene.frame_start, scene.frame_end))
    if len(frames) == 1:
        return "frame %d" % frames[0]
    step = frames[1] - frames[0]
    return "frames %d-%d%s (%d frames)" % (frames[0], frames[-1],
                                           " by %d" % step if step > 1 else "", len(frames))


def plan_line(frames, args, scene):
    """The first line of a run: what will render, at what size and
    samples, to which output pattern (#### kept, the extension added as
    Blender adds it)."""
    render = scene.render
    pattern = bpy.path.abspath(render.filepath)
    if render.use_file_extension and not pattern.endswith(render.file_extension):
        pattern += render.file_extension
    width, height = _size(scene)
    return ("sunlit.batch: rendering %s, %dx%d, %d samples, to %s"
            % (_frames_text(frames, args, scene), width, height, scene.sunlit.samples,
               pattern))


def _open_blend(path):
    """Open the .blend named on the command line (python -m under the bpy
    module, which has no blender -b FILE)."""
    path = os.path.abspath(path)
    if not os.path.isfile(path):
        raise BatchError("%s: no such file" % path)
    try:
        bpy.ops.wm.open_mainfile(filepath=path)
    except RuntimeError as error:
        raise BatchError("cannot open %s: %s" % (path, str(error).strip())) from error


def run(args, scene=None, out=sys.stdout):
    """Render the frames with the overrides; returns the failed frames as
    [(frame, message)]. Raises BatchError before any frame when an
    override cannot be applied. With --analysis, each frame's entry holds
    the warnings its render reported (the log's, each once)."""
    # The engine first: a file opened without it warns that its engine is
    # not available.
    _ensure_engine()
    if getattr(args, "blend", None):
        _open_blend(args.blend)
        scene = None  # the file's own scene
    scene = scene or bpy.context.scene
    overrides = Overrides(scene)
    failed, analyses = [], []
    frame_before = scene.frame_current
    try:
        overrides.apply(args)
        frames = frames_to_render(args, scene)
        print(plan_line(frames, args, scene), file=out, flush=True)
        for frame in frames:
            start = time.monotonic()
            entry = None
            if args.analysis:
                scene.frame_set(frame)
                entry = _analysis(scene, frame)
                analyses.append(entry)
            reported.forget()
            try:
                path = _render_frame(scene, frame)
            except RuntimeError as error:
                message = str(error).strip().replace("\n", "; ")
                failed.append((frame, message))
                print("sunlit.batch: frame %d FAILED after %.2f s: %s"
                      % (frame, time.monotonic() - start, message), file=out, flush=True)
                continue
            finally:
                if entry is not None:
                    # What the engine reported for this frame, as the log has it.
                    entry["warnings"] = reported.last_reported(scene.name, frame)
            print("sunlit.batch: frame %d: %d samples, %dx%d, %.2f s -> %s"
                  % ((frame, scene.sunlit.samples) + _size(scene)
                     + (time.monotonic() - start, path)), file=out, flush=True)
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


def _module_args():
    """The arguments: after '--' under Blender's executable; under the bpy
    module (python -m sunlit.batch, no '--'), all of them."""
    if "--" in sys.argv or bpy.app.binary_path:
        return script_args()
    return sys.argv[1:]


def main(argv=None):
    """Entry point for --python-expr and python -m; argv: the arguments
    (default: after '--', or all of them under the bpy module)."""
    args = parse(_module_args() if argv is None else argv)  # usage errors exit 2
    if args.blend is None and not bpy.app.binary_path and not bpy.data.filepath:
        parser().error("name the .blend to render (python -m sunlit.batch FILE.blend ...)")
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


if __name__ == "__main__":
    # python -m sunlit.batch: run the package's own module (the farm and
    # scripts import that one), not this __main__ copy of it.
    import importlib

    importlib.import_module(__spec__.name).main()
