"""Run inside Blender (tests/blender/run.py runs it under both lanes):
    blender -b --factory-startup --python-exit-code 1 -P this
    VENV/bin/python this                        (the bpy module)

What the add-on does when its surroundings fail (issue 10, docs/addon.md
"When things go wrong"); each case leaves Blender running with a message
that names what failed, and touches no user file:

- the library missing, not a shared object, or of another version (a tiny
  library built here with cc, exporting only sunlit_version_number and
  sunlit_version_string): in a child Blender of the same kind, with
  SUNLIT_LIBRARY pointing there, the add-on enables, a Sunlit render fails
  with an error naming the library and the problem, and the script ends
  with status 0;
- the world's HDRI unreadable (a truncated .exr, a file of zeros, a folder;
  a file without read permission when not run as root): the render and
  Extract Sun fail with a message naming the file;
- the disk full while writing (a 256 kB tmpfs filled up, when this runs as
  root and mount works; else a folder that does not exist): Extract Sun's
  residual map, sunlit.batch --output and --analysis fail with a message,
  and a file already there with known bytes stays byte for byte the same,
  with no temporary left beside it;
- Blender quitting during a render: a child sent SIGTERM mid-render, a
  child whose render calls bpy.ops.wm.quit_blender mid-render, one with a
  bpy.app.timers timer that would quit (it cannot fire during a background
  render), with the UI under xvfb-run (executable only) a timer quitting
  while an F12 render job runs, and a child that exits (sys.exit) while
  the library's render threads run: no crash (no other signal, no
  "Segmentation fault", no abort), no hang, and the output either complete
  or absent.

The disk-full cases run on a tmpfs the script mounts when it runs as root;
it unmounts it at the end.
"""

# tests/blender/run.py runs this in a process of its own, not a shared one:
OWN_PROCESS = "it judges child Blenders' exit codes, signals and quits"

import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_probe  # noqa: E402
import engine_testing as et  # noqa: E402
from engine_testing import sunlit  # noqa: E402
from sunlit import batch, extracted, native, operators  # noqa: E402
from sunlit.engine import engine, session  # noqa: E402

HERE = os.path.abspath(__file__)
CRASH_WORDS = ("Segmentation fault", "core dumped", "Aborted", "Fatal Python error",
               "AddressSanitizer", "terminate called", "Assertion", "Traceback")
CHILD_TIMEOUT_S = 60


def child_env(**changes):
    env = dict(os.environ)
    env.update(changes)
    return env


def run_child(kind, env=None, timeout=CHILD_TIMEOUT_S, folder=""):
    """Run this script as `child KIND FOLDER` in a Blender of the same
    kind; (exit status or 'timeout', output)."""
    argv = blender_probe.blender_argv(script=HERE, args=["child", kind, folder])
    if "--python-exit-code" in argv:
        # 3 for an exception in the script: Blender 3.4 itself exits 1 when
        # the last render of a -b session failed (below).
        argv[argv.index("--python-exit-code") + 1] = "3"
    try:
        done = subprocess.run(argv, capture_output=True, text=True, timeout=timeout,
                              env=env or child_env(), stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired as expired:
        return "timeout", (expired.stdout or b"").decode(errors="replace") \
            if isinstance(expired.stdout, bytes) else (expired.stdout or "")
    return done.returncode, done.stdout + done.stderr


def crash_words(output):
    return [word for word in CRASH_WORDS if word in output]


def marker(output, name):
    """The text after 'NAME:' on the child's output lines."""
    return [line.split(":", 1)[1].strip() for line in output.splitlines()
            if line.startswith(name + ":")]


# ---- the library missing or of another version --------------------------------

WRONG_VERSION_C = r"""
unsigned sunlit_version_number(void) { return 10203; }
const char *sunlit_version_string(void) { return "1.2.3"; }
"""


def case_library(checks, folder):
    libraries = {"missing": os.path.join(folder, "no-such-folder", "libsunlit.so")}
    text = os.path.join(folder, "text", "libsunlit.so")
    os.makedirs(os.path.dirname(text))
    with open(text, "w") as f:
        f.write("not a shared object\n")
    libraries["not a shared object"] = text
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc:
        source = os.path.join(folder, "wrong.c")
        with open(source, "w") as f:
            f.write(WRONG_VERSION_C)
        wrong = os.path.join(folder, "wrong", "libsunlit.so")
        os.makedirs(os.path.dirname(wrong))
        subprocess.run([cc, "-shared", "-fPIC", "-o", wrong, source], check=True)
        libraries["version 1.2.3"] = wrong
    else:
        checks.check("a C compiler to build a library of another version", False,
                     "no cc, gcc or clang on PATH")
    expected = {"missing": "No such file", "not a shared object": "cannot load",
                "version 1.2.3": "version 1.2.3"}
    for what, path in libraries.items():
        status, output = run_child("library", env=child_env(SUNLIT_LIBRARY=path))
        enabled = marker(output, "ENABLED")
        errors = marker(output, "RENDER-ERROR")
        analyze = marker(output, "ANALYZE-ERROR")
        checks.check("library %s: the add-on enables" % what, enabled == ["yes"],
                     "; ".join(marker(output, "ENABLE-FAILED")) or
                     ("" if enabled else output[-300:]))
        checks.check("library %s: a Sunlit render fails naming the library and the problem"
                     % what, bool(errors) and path in errors[0]
                     and expected[what] in errors[0], errors or output[-400:])
        checks.check("library %s: Analyze World HDRI fails naming the library" % what,
                     bool(analyze) and path in analyze[0], analyze or output[-400:])
        # Blender 3.4 run with -b exits 1 after a failed render, any
        # engine's (a Workbench render without a camera does too); 5.0's
        # module exits as the script does.
        allowed = (0,) if blender_probe.is_module() else (0, 1)
        checks.check("library %s: the script runs to its end and Blender exits %s, no crash"
                     % (what, " or ".join(map(str, allowed))),
                     marker(output, "END") == ["the script ran to its end"]
                     and status in allowed and not crash_words(output),
                     "status %s %s" % (status, crash_words(output)))


def child_library():
    try:
        sunlit.register()
        print("ENABLED: yes", flush=True)
    except Exception as error:
        print("ENABLE-FAILED: %s: %s" % (type(error).__name__, error), flush=True)
        return
    et.build_scene(width=16, height=12, samples=1)
    try:
        bpy.ops.render.render()
        print("RENDER-OK: the render did not fail", flush=True)
    except RuntimeError as error:
        print("RENDER-ERROR: %s" % " ".join(str(error).split()), flush=True)
    try:
        # A file that exists (this script): the library is needed to read it.
        world_with_map(bpy.context.scene, HERE)
        result = bpy.ops.sunlit.analyze_world()
        print("ANALYZE-OK: %s" % result, flush=True)
    except RuntimeError as error:
        print("ANALYZE-ERROR: %s" % " ".join(str(error).split()), flush=True)
    sunlit.unregister()
    print("END: the script ran to its end", flush=True)


# ---- the HDRI unreadable -------------------------------------------------------


def world_with_map(scene, path):
    """The scene's world shows `path` through an Environment Texture (an
    image data-block that points at the file; Blender does not read it)."""
    world = scene.world
    nodes, links = world.node_tree.nodes, world.node_tree.links
    for node in [n for n in nodes if n.type == "TEX_ENVIRONMENT"]:
        nodes.remove(node)
    texture = nodes.new("ShaderNodeTexEnvironment")
    image = bpy.data.images.new(os.path.basename(path) or "map", 8, 4, float_buffer=True)
    image.source = "FILE"
    image.filepath = path
    texture.image = image
    links.new(texture.outputs["Color"], nodes["Background"].inputs["Color"])
    return texture


def good_map(path, width=64):
    import numpy as np

    rgb = np.full((width // 2, width, 3), 0.5, dtype=np.float32)
    rgb[3:5, 10:12] = 5000.0  # a sun
    with native.Image.from_array(rgb) as image:
        image.write_exr(path)


def tagged():
    """Whether anything Extract Sun adds is in the file."""
    return any(extracted.TAG in block for collection in (bpy.data.objects, bpy.data.lights,
                                                        bpy.data.images)
               for block in collection)


def shown(scene):
    nodes = [n for n in scene.world.node_tree.nodes if n.type == "TEX_ENVIRONMENT"]
    return nodes[0].image.filepath if nodes and nodes[0].image else None


def operator_error(call):
    """(result, message) of an operator that may raise on an ERROR report."""
    try:
        return call(), ""
    except RuntimeError as error:
        return None, " ".join(str(error).split())


def case_hdri(checks, folder):
    good = os.path.join(folder, "good.exr")
    good_map(good)
    with open(good, "rb") as f:
        data = f.read()
    bad = {}
    bad["truncated .exr"] = os.path.join(folder, "truncated.exr")
    with open(bad["truncated .exr"], "wb") as f:
        f.write(data[:len(data) // 2])
    bad["a file of zeros"] = os.path.join(folder, "zeros.exr")
    with open(bad["a file of zeros"], "wb") as f:
        f.write(bytes(4096))
    bad["a folder"] = os.path.join(folder, "folder.exr")
    os.mkdir(bad["a folder"])
    if os.geteuid() != 0:
        bad["no read permission"] = os.path.join(folder, "locked.exr")
        shutil.copy(good, bad["no read permission"])
        os.chmod(bad["no read permission"], 0)
    else:
        blender_probe.skipped("an HDRI without read permission",
                              "running as root, which reads it anyway")
    scene = et.build_scene(width=16, height=12, samples=1)
    for what, path in bad.items():
        world_with_map(scene, path)
        name = os.path.basename(path)
        _, error = operator_error(lambda: et.render_to_exr(scene, folder, "hdri"))
        checks.check("HDRI %s: the render fails naming the file" % what,
                     error and name in error, error)
        result, error = operator_error(bpy.ops.sunlit.extract_sun)
        checks.check("HDRI %s: Extract Sun fails naming the file, the world untouched" % what,
                     result != {"FINISHED"} and name in error
                     and shown(scene) == path and not tagged(), error)
    world_with_map(scene, good)
    _, error = operator_error(lambda: et.render_to_exr(scene, folder, "hdri-good"))
    checks.check("HDRI: a readable map renders afterwards", not error, error)


# ---- the disk full -------------------------------------------------------------


class FullFolder:
    """A folder where writing fails: a small tmpfs filled up (root, mount
    available), else a folder that does not exist. `known(name)` puts a
    file of known bytes there first (tmpfs only)."""

    def __init__(self, folder):
        self.path = os.path.join(folder, "full")
        os.mkdir(self.path)
        self.mounted = False
        if os.geteuid() == 0 and shutil.which("mount"):
            done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs",
                                   self.path], capture_output=True, text=True)
            self.mounted = done.returncode == 0
            self.why = done.stderr.strip()
        else:
            self.why = "not root"
        if not self.mounted:
            os.rmdir(self.path)
            self.path = os.path.join(folder, "no-such-folder")
        self.known = {}

    def put(self, name, data):
        if self.mounted:
            path = os.path.join(self.path, name)
            with open(path, "wb") as f:
                f.write(data)
            self.known[path] = data

    def fill(self):
        if self.mounted:
            try:
                with open(os.path.join(self.path, "filler"), "wb") as f:
                    while True:
                        f.write(bytes(4096))
                        f.flush()
            except OSError:
                pass

    def intact(self):
        """(every known file byte for byte the same, no stray file)."""
        same = all(open(p, "rb").read() == d for p, d in self.known.items())
        stray = sorted(set(os.listdir(self.path)) - {os.path.basename(p) for p in self.known}
                       - {"filler"}) if self.mounted else \
            ([] if not os.path.exists(self.path) else ["the folder"])
        return same, stray

    def close(self):
        if self.mounted:
            subprocess.run(["umount", self.path], check=False)
            os.rmdir(self.path)


def case_disk_full(checks, folder):
    full = FullFolder(folder)
    print("disk full as %s" % ("a 256 kB tmpfs filled up" if full.mounted
                               else "a folder that does not exist (no tmpfs: %s)" % full.why))
    try:
        map_path = os.path.join(folder, "sky.exr")
        good_map(map_path, width=256)
        full.put("sky-sunlit-residual.exr", b"the user's own file\n")
        full.put("out-0001.exr", b"the last good render\n")
        full.put("report.json", b'{"frames": []}\n')
        full.fill()
        scene = et.build_scene(width=32, height=24, samples=1)
        world_with_map(scene, map_path)
        writable = operators._output_folder
        operators._output_folder = lambda: full.path
        try:
            result, error = operator_error(bpy.ops.sunlit.extract_sun)
        finally:
            operators._output_folder = writable
        checks.check("disk full: Extract Sun fails with a message, the world untouched",
                     result != {"FINISHED"} and error and not tagged(), error)
        same, stray = full.intact()
        checks.check("disk full: Extract Sun leaves the folder's files as they were",
                     same and not stray, "stray %s" % stray)

        world_with_map(scene, map_path)  # in case Extract changed it
        args = batch.parse(["--frames", "1", "--output", os.path.join(full.path,
                                                                      "out-####.exr")])
        failed = batch.run(args)
        checks.check("disk full: batch --output reports the frame failed",
                     len(failed) == 1 and failed[0][0] == 1, failed)
        same, stray = full.intact()
        checks.check("disk full: batch --output leaves the old output as it was",
                     same and not stray, "stray %s" % stray)

        report = os.path.join(full.path, "report.json")
        args = batch.parse(["--frames", "1", "--analysis", report, "--output",
                            os.path.join(folder, "ok-####.exr")])
        try:
            batch.run(args)
            error = ""
        except (OSError, batch.BatchError) as failure:
            error = str(failure)
        checks.check("disk full: batch --analysis fails with a message naming the file",
                     report in error or (not full.mounted and full.path in error), error)
        same, stray = full.intact()
        checks.check("disk full: batch --analysis leaves the old report as it was",
                     same and not stray, "stray %s" % stray)

        # Blender writes the still itself: the add-on only renders.
        scene.render.filepath = os.path.join(full.path, "out-0001.exr")
        _, error = operator_error(lambda: bpy.ops.render.render(write_still=True))
        same, _ = full.intact()
        print("render write_still into the full folder: %s; the old file %s"
              % (error or "no error raised", "unchanged" if same else "CHANGED by Blender"))
        checks.check("disk full: Blender keeps running after write_still fails",
                     bpy.context.scene is not None)
    finally:
        full.close()


# ---- Blender quitting during a render ------------------------------------------


def big_scene(folder):
    """A render of many seconds, written to folder/out.exr."""
    scene = et.build_scene(width=320, height=240, samples=100000)
    scene.sunlit.time_limit_s = 4.0
    scene.render.filepath = os.path.join(folder, "out.exr")
    scene.render.image_settings.file_format = "OPEN_EXR"
    return scene


def child_render(folder, quit_at=None):
    sunlit.register()
    big_scene(folder)
    if quit_at is not None:
        update = engine.EngineSink.update

        def quitting(sink, passes, final):
            update(sink, passes, final)
            sink.count = getattr(sink, "count", 0) + 1
            if sink.count == quit_at:
                print("QUITTING: after pass %d" % sink.count, flush=True)
                bpy.ops.wm.quit_blender()

        engine.EngineSink.update = quitting
    print("RENDERING: start", flush=True)
    bpy.ops.render.render(write_still=True)
    print("RENDERED: the render ended", flush=True)


def child_timer(folder):
    """A bpy.app.timers timer that would quit during the render."""
    sunlit.register()
    big_scene(folder)
    start = time.monotonic()

    def quit_now():
        print("TIMER: fired after %.1f s" % (time.monotonic() - start), flush=True)
        bpy.ops.wm.quit_blender()

    bpy.app.timers.register(quit_now, first_interval=1.0)
    bpy.ops.render.render(write_still=True)
    print("RENDERED: after %.1f s" % (time.monotonic() - start), flush=True)


def child_gui_quit(folder):
    """With Blender's UI (under Xvfb): F12 as a render job, then
    wm.quit_blender from a timer once the job has shown two passes."""
    sunlit.register()
    bpy.context.preferences.view.use_save_prompt = False  # no dialog to answer
    big_scene(folder)
    passes = []
    update = engine.EngineSink.update

    def counting(sink, pass_pixels, final):
        update(sink, pass_pixels, final)
        passes.append(final)

    engine.EngineSink.update = counting

    def start():
        print("STARTED: %s" % bpy.ops.render.render("INVOKE_DEFAULT", write_still=True),
              flush=True)

    def quit_when_rendering():
        if len(passes) < 2:
            return 0.1
        print("QUITTING: after pass %d, render job running %s"
              % (len(passes), bpy.app.is_job_running("RENDER")), flush=True)
        bpy.ops.wm.quit_blender()
        return None

    bpy.app.timers.register(start, first_interval=0.5)
    bpy.app.timers.register(quit_when_rendering, first_interval=1.0)


def child_exit(folder):
    """sys.exit while the library's render threads run."""
    sunlit.register()
    big_scene(folder)
    frame = session.FrameRender(bpy.context.evaluated_depsgraph_get()).prepare()
    frame.render.start()
    time.sleep(0.5)
    state = frame.render.progress["state"]
    print("EXITING: render %s" % state, flush=True)
    sys.exit(0)


def output_ok(path):
    """'absent' or 'complete' (a whole 320 x 240 image), else what is wrong."""
    if not os.path.exists(path):
        return "absent"
    try:
        with native.Image.load(path) as image:
            if (image.width, image.height) == (320, 240):
                return "complete"
            return "%d x %d" % (image.width, image.height)
    except native.SunlitError as error:
        return "unreadable: %s" % error


def case_sigterm(checks, folder):
    out = os.path.join(folder, "sigterm")
    os.mkdir(out)
    argv = blender_probe.blender_argv(script=HERE, args=["child", "render", out])
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, stdin=subprocess.DEVNULL)
    lines, started = [], threading.Event()

    def read():
        for line in process.stdout:
            lines.append(line)
            if line.startswith("Sunlit | frame"):
                started.set()
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    rendering = started.wait(CHILD_TIMEOUT_S)
    process.send_signal(signal.SIGTERM)
    try:
        status = process.wait(CHILD_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        process.kill()
        status = "timeout"
    reader.join(5)
    output = "".join(lines)
    checks.check("SIGTERM mid-render: the render had started", rendering, output[-300:])
    checks.check("SIGTERM mid-render: ends by that signal or an exit status, at once, no crash",
                 status != "timeout" and (status == -signal.SIGTERM or status >= 0)
                 and not crash_words(output), "status %s %s" % (status, crash_words(output)))
    state = output_ok(os.path.join(out, "out.exr"))
    checks.check("SIGTERM mid-render: the output complete or absent",
                 state in ("absent", "complete"), state)


def case_quit(checks, folder):
    out = os.path.join(folder, "quit")
    os.mkdir(out)
    status, output = run_child("quit", folder=out)
    quitting, rendered = marker(output, "QUITTING"), marker(output, "RENDERED")
    checks.check("quit_blender mid-render: the quit was asked during the render",
                 bool(quitting), "%s; the render then %s" % (
                     quitting, "ran to its end (Blender quits after it)" if rendered
                     else "did not return (Blender quit at once)") if quitting
                 else output[-300:])
    checks.check("quit_blender mid-render: exits, no crash, no hang",
                 status != "timeout" and status >= 0 and not crash_words(output),
                 "status %s %s" % (status, crash_words(output) or output[-300:]))
    state = output_ok(os.path.join(out, "out.exr"))
    checks.check("quit_blender mid-render: the output complete or absent",
                 state in ("absent", "complete"), state)


def case_timer(checks, folder):
    out = os.path.join(folder, "timer")
    os.mkdir(out)
    status, output = run_child("timer", folder=out)
    fired = marker(output, "TIMER")
    # Without Blender's UI there is no event loop while a render runs, so
    # a timer cannot fire during it (measured in both Blenders).
    checks.check("a quit timer in background mode: no crash, no hang, the output whole",
                 status == 0 and not crash_words(output) and marker(output, "RENDERED")
                 and output_ok(os.path.join(out, "out.exr")) == "complete",
                 "status %s %s; timer fired: %s" % (status, crash_words(output),
                                                   fired or "no (no event loop)"))


def case_gui_quit(checks, folder):
    xvfb = shutil.which("xvfb-run")
    if blender_probe.is_module() or not xvfb:
        blender_probe.skipped("quitting from a timer during an F12 render job",
                              "the bpy module has no UI" if xvfb else "no xvfb-run")
        return
    out = os.path.join(folder, "gui")
    os.mkdir(out)
    argv = [xvfb, "-a", "-s", "-screen 0 1024x768x24", bpy.app.binary_path,
            "--factory-startup", "--python-exit-code", "3", "-P", HERE, "--",
            "child", "gui-quit", out]
    try:
        done = subprocess.run(argv, capture_output=True, text=True, timeout=CHILD_TIMEOUT_S,
                              env=child_env(), stdin=subprocess.DEVNULL)
        status, output = done.returncode, done.stdout + done.stderr
    except subprocess.TimeoutExpired:
        status, output = "timeout", ""
    quitting = marker(output, "QUITTING")
    checks.check("UI: wm.quit_blender from a timer while an F12 render job runs",
                 bool(quitting) and quitting[0].endswith("running True"),
                 quitting or output[-300:])
    checks.check("UI: Blender quits, no crash, no hang",
                 status == 0 and not crash_words(output),
                 "status %s %s" % (status, crash_words(output) or output[-300:]))
    # Blender stops the job; the engine sees test_break, keeps its last
    # complete pass and Blender writes it: a whole image of fewer samples.
    state = output_ok(os.path.join(out, "out.exr"))
    checks.check("UI: the output complete or absent", state in ("absent", "complete"), state)


def case_exit(checks, folder):
    out = os.path.join(folder, "exit")
    os.mkdir(out)
    status, output = run_child("exit", folder=out)
    checks.check("sys.exit while render threads run: the render was running",
                 marker(output, "EXITING") == ["render running"], output[-300:])
    checks.check("sys.exit while render threads run: exits 0, no crash, no hang",
                 status == 0 and not crash_words(output),
                 "status %s %s" % (status, crash_words(output) or output[-300:]))


def main(checks):
    folder = et.temp_folder()
    try:
        case_library(checks, folder)
        sunlit.register()
        try:
            case_hdri(checks, folder)
            case_disk_full(checks, folder)
        finally:
            sunlit.unregister()
        case_sigterm(checks, folder)
        case_quit(checks, folder)
        case_timer(checks, folder)
        case_gui_quit(checks, folder)
        case_exit(checks, folder)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


args = blender_probe.script_args()
if args[:1] == ["child"]:
    kind, where = args[1], args[2] if len(args) > 2 else ""
    if kind == "library":
        child_library()
    elif kind == "render":
        child_render(where)
    elif kind == "quit":
        child_render(where, quit_at=2)
    elif kind == "timer":
        child_timer(where)
    elif kind == "gui-quit":
        child_gui_quit(where)
    elif kind == "exit":
        child_exit(where)
else:
    blender_probe.run(main, "test_robustness")
