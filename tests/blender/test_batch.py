"""Run inside Blender (tests/blender/run.py runs it under both lanes):
    blender -b --factory-startup --python-exit-code 1 -P this
    VENV/bin/python this                        (the bpy module)

sunlit.batch and headless renders, each in a child Blender of the same kind
on a saved .blend: a white Lambertian plane (albedo 0.8, direct light only)
seen from above under a sky of radiance 1 with a sun disc, so that a
render's mean is rho * E_h / pi of the world's horizontal illuminance E_h.

- --frames/--output: the frames asked for and no other, named as
  Blender's #### and // patterns, one batch line and the engine's progress
  lines (at most one per pass, in order, the last one the final pass) per
  frame; without --frames the scene's current frame only, with
  --animation the scene's range by its step (or --frames' range by it);
  the first line says what will render (frames, size, samples, pattern);
- the log: each warning of a frame once (Blender's report; no second
  "Sunlit: warning:" line), the same set in --analysis' JSON for that
  frame, and no line naming the hidden temporary file a frame is saved
  under;
- python -m sunlit.batch FILE.blend with the add-on's folder on
  PYTHONPATH (the bpy module's form), and its messages for a missing
  .blend and for a Python without bpy;
- --samples: the renderer's own progress says it took that many samples;
- --hdri: the same map twice as bright doubles the image (same seed);
- --mode and --analysis: the JSON report has each frame, the mode asked
  for and the sun where the map has it; COMPENSATE brightens the image by
  the factor the report's sun scale predicts, 1 + (scale - 1) E_sun,h / E_h;
- --border: outside the border the image is black, inside it is the full
  render's;
- a world whose HDRI file is missing fails each frame: exit status 1 and
  a message naming the frame and the file; usage errors exit 2;
- the overrides are never saved: the .blend is byte for byte the same, and
  run() in this process puts every setting back;
- headless `blender -b file.blend -E SUNLIT -f 1` and `-s 1 -e 3 -a` with
  the add-on build.sh installed and enabled (Debian's Blender; under the
  bpy module the same through read_userpref and render.render).
"""

# tests/blender/run.py runs this in a process of its own, not a shared one:
OWN_PROCESS = "it runs blender -b batch renders and judges their exit codes"

import hashlib
import json
import math
import os
import re
import subprocess
import sys
import tempfile

import bpy
import numpy as np

ROOT = os.path.abspath(os.environ.get("SUNLIT_ROOT",
                                      os.path.join(os.path.dirname(__file__), "..", "..")))
ADDON = os.path.join(ROOT, "addon")
sys.path.insert(0, ADDON)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import addon_utils  # noqa: E402
import blender_probe  # noqa: E402
from sunlit import native  # noqa: E402

ALBEDO = 0.8
SUN_ELEVATION, SUN_AZIMUTH, SUN_RADIUS_DEG = 40.0, 60.0, 2.0
SUN_E_N = 3 * math.pi  # normal illuminance of the disc, map units (the sky's E_h is pi)
WIDTH, HEIGHT, SAMPLES = 32, 24, 16
LUMA = np.array([0.2126, 0.7152, 0.0722])
PROGRESS = re.compile(r"^Sunlit \| frame (\d+) \| pass (\d+)/(\d+) \| (\d+) samples", re.M)


def make_panorama(path, gain=1.0, width=512):
    """Sky 1 over ground 0.2 with a uniform sun disc (pixel centres), times
    `gain`; returns the map's horizontal illuminance E_h."""
    height = width // 2
    v = (np.arange(height) + 0.5) / height
    u = (np.arange(width) + 0.5) / width
    elevation = (np.pi * (0.5 - v))[:, None]
    phi = (2 * np.pi * (0.5 - u))[None, :]
    # Blender's equirectangular convention: the centre looks along +X, u
    # grows towards -Y (docs/rendering.md); azimuth from north (+Y) to east.
    e, a = math.radians(SUN_ELEVATION), math.radians(SUN_AZIMUTH)
    centre = (math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e))
    dot = (np.cos(elevation) * np.cos(phi) * centre[0]
           + np.cos(elevation) * np.sin(phi) * centre[1] + np.sin(elevation) * centre[2])
    rgb = np.where(elevation > 0, 1.0, 0.2) * np.ones((height, width))
    disc = dot >= math.cos(math.radians(SUN_RADIUS_DEG))
    solid = np.sum(disc * np.cos(elevation)) * (2 * np.pi / width) * (np.pi / height)
    rgb = rgb + disc * SUN_E_N / solid
    image = native.Image.from_array((gain * np.repeat(rgb[..., None], 3, axis=2))
                                    .astype(np.float32))
    image.write_exr(path)
    return image.horizontal_illuminance()


def build_scene(folder, panorama):
    """The plane, an orthographic camera from above and the world; Sunlit
    settings of the file: 16 samples, direct light only, 32 x 24 EXR."""
    scene = bpy.context.scene
    material = blender_probe.white_plane_from_above(ALBEDO)
    material.diffuse_color = (ALBEDO, ALBEDO, ALBEDO, 1.0)
    blender_probe.show_world(panorama, 0.0, name="batch-world")
    scene.render.engine = "SUNLIT"
    scene.sunlit.samples = SAMPLES
    scene.sunlit.max_bounces = 0
    scene.sunlit.seed = 7
    scene.world.sunlit.mode = "OFF"
    # The uniform sky fits CIE type 5, an overcast one, under which the
    # default Fitted sky ratio asks for no direct sun (no_sun_target): the
    # IES clear ratio gives COMPENSATE a scale to check (2.32).
    scene.world.sunlit.compensation_ratio = "IES"
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = os.path.join(folder, "saved-output-")
    scene.frame_start, scene.frame_end = 1, 5
    path = os.path.join(folder, "scene.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    return path


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def pixels(path):
    return native.Image.load(path).to_array()


def mean_luminance(path):
    return float((pixels(path)[..., :3] @ LUMA).mean())


class Child:
    """One child Blender's run: exit status and output."""

    def __init__(self, argv, env=None, cwd=None):
        # One stream, so that the lines keep their order (a frame's warnings
        # before its batch line).
        process = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                 text=True, timeout=180, stdin=subprocess.DEVNULL, env=env,
                                 cwd=cwd)
        self.status, self.output = process.returncode, process.stdout

    def show(self, what):
        print("---- %s: exit %d\n%s\n----" % (what, self.status, self.output[-4000:]))

    def progress(self):
        """{frame: [(pass, total, samples), ...]} from the engine's lines."""
        lines = {}
        for frame, done, total, samples in PROGRESS.findall(self.output):
            lines.setdefault(int(frame), []).append((int(done), int(total), int(samples)))
        return lines

    def first_batch_line(self):
        found = re.search(r"^sunlit\.batch: .*$", self.output, re.M)
        return found.group(0) if found else None

    def warnings(self):
        """{frame: [warning text, ...]}: every warning line between a
        frame's start and its batch line, in Blender's report form
        ('Warning: ...'; 5.0's log form '... | WARNING ...') or the
        add-on's own ('Sunlit: warning: ...'), so a text said twice is
        listed twice."""
        frames, pending = {}, []
        for line in self.output.splitlines():
            done = re.match(r"^sunlit\.batch: frame (\d+)(:| FAILED)", line)
            if done:
                frames[int(done.group(1))] = pending
                pending = []
                continue
            said = (re.match(r"^(?:Warning|Sunlit: warning): (.*)$", line)
                    or re.match(r"^.*\|\s*WARNING (.*)$", line))
            if said:
                pending.append(said.group(1).strip())
        return frames


def check_log(checks, what, child, frames, folder):
    """Each frame's warnings once each, and no line naming a temporary
    file; returns {frame: warnings}."""
    said = child.warnings()
    checks.check("%s: warnings gathered for frames %s" % (what, list(frames)),
                 sorted(said) == list(frames), sorted(said))
    for frame in frames:
        texts = said.get(frame, [])
        # The test map's sun is clipped and its scale assumed: the world
        # warns, so a frame that says nothing would hide the check.
        checks.check("%s: frame %d warns (the test map's clipped sun)" % (what, frame),
                     len(texts) >= 2, texts)
        twice = sorted(t for t in set(texts) if texts.count(t) > 1)
        checks.check("%s: frame %d, each warning once" % (what, frame), not twice, twice)
    checks.check("%s: no 'Sunlit: warning:' line beside Blender's own" % what,
                 "Sunlit: warning:" not in child.output)
    hidden = [line for line in child.output.splitlines() if ".sunlit-" in line]
    checks.check("%s: no line names a temporary file" % what, not hidden, hidden[:3])
    saved = re.findall(r"^sunlit\.batch: frame \d+: .* -> (\S+)$", child.output, re.M)
    checks.check("%s: each frame's line names its final file" % what,
                 len(saved) == len(frames) and all(os.path.isfile(p) and os.path.dirname(
                     p).startswith(folder) and not os.path.basename(p).startswith(".")
                     for p in saved), saved)
    return said


def batch(blend, *args):
    """sunlit.batch.main() in a child Blender started on `blend`
    (--factory-startup: batch registers the add-on itself)."""
    expr = ("import sys; sys.path.insert(0, %r); import sunlit.batch; sunlit.batch.main()"
            % ADDON)
    return Child(blender_probe.blender_argv(blend=blend, expr=expr, args=list(args)))


def check_progress(checks, what, child, frames, samples):
    progress = child.progress()
    checks.check("%s: progress lines for frames %s" % (what, list(frames)),
                 sorted(progress) == list(frames), sorted(progress))
    for frame in frames:
        lines = progress.get(frame, [])
        passes = [done for done, _, _ in lines]
        # The engine prints a line when it sees passes done, at most one per
        # pass (passes finishing between two polls share a line).
        checks.check("%s: frame %d, progress lines in pass order, the last the final pass"
                     % (what, frame),
                     lines and passes == sorted(set(passes)) and passes[-1] == lines[-1][1],
                     lines)
        checks.check("%s: frame %d, the renderer took %d samples" % (what, frame, samples),
                     lines and lines[-1][2] == samples, lines[-1:] if lines else None)


def case_frames_output(checks, folder, blend):
    out = os.path.join(folder, "frames")
    child = batch(blend, "--frames", "2-3", "--output", os.path.join(out, "f_####"))
    if child.status != 0:
        child.show("--frames 2-3")
    checks.check("--frames 2-3: exit 0", child.status == 0, child.status)
    written = sorted(os.listdir(out)) if os.path.isdir(out) else []
    checks.check("--output f_####: frames 2 and 3 and no other", written == [
        "f_0002.exr", "f_0003.exr"], written)
    lines = re.findall(r"^sunlit\.batch: frame (\d+): ", child.output, re.M)
    checks.check("one batch line per frame", lines == ["2", "3"], lines)
    first = child.first_batch_line()
    checks.check("--frames 2-3: the first line says frames, size, samples and pattern",
                 first == "sunlit.batch: rendering frames 2-3 (2 frames), %dx%d, %d samples, "
                 "to %s" % (WIDTH, HEIGHT, SAMPLES, os.path.join(out, "f_####.exr")), first)
    check_progress(checks, "--frames 2-3", child, [2, 3], SAMPLES)
    check_log(checks, "--frames 2-3", child, [2, 3], folder)
    return os.path.join(out, "f_0002.exr")


def case_samples(checks, folder, blend):
    child = batch(blend, "--samples", "3", "--frames", "1",
                  "--output", os.path.join(folder, "samples", "s_####"))
    checks.check("--samples 3: exit 0", child.status == 0, child.status)
    if child.status != 0:
        child.show("--samples 3")
    check_progress(checks, "--samples 3", child, [1], 3)


def case_hdri(checks, folder, blend, reference):
    bright = os.path.join(folder, "bright.exr")
    make_panorama(bright, gain=2.0)
    child = batch(blend, "--hdri", bright, "--frames", "2",
                  "--output", os.path.join(folder, "hdri", "h_####"))
    if child.status != 0:
        child.show("--hdri")
    checks.check("--hdri: exit 0", child.status == 0, child.status)
    path = os.path.join(folder, "hdri", "h_0002.exr")
    if os.path.isfile(path) and os.path.isfile(reference):
        ratio = mean_luminance(path) / mean_luminance(reference)
        # Same seed, same samples, a map scaled by 2: the estimator scales
        # by 2 exactly but for float rounding.
        checks.check("--hdri twice as bright: the image doubles", abs(ratio - 2) < 0.01,
                     "%.5f" % ratio)
    else:
        checks.check("--hdri wrote its frame", False, path)


def case_mode_analysis(checks, folder, blend, e_h):
    means, reports = {}, {}
    for mode in ("OFF", "COMPENSATE"):
        report = os.path.join(folder, "analysis-%s.json" % mode)
        child = batch(blend, "--mode", mode, "--frames", "1-2", "--analysis", report,
                      "--output", os.path.join(folder, "mode-%s" % mode, "m_####"))
        if child.status != 0:
            child.show("--mode %s" % mode)
        checks.check("--mode %s --analysis: exit 0" % mode, child.status == 0, child.status)
        if not checks.check("--analysis %s written" % mode, os.path.isfile(report), report):
            return
        with open(report) as f:
            reports[mode] = json.load(f)
        said = check_log(checks, "--mode %s" % mode, child, [1, 2], folder)
        for entry in reports[mode]["frames"]:
            logged = said.get(entry.get("frame"), [])
            listed = entry.get("warnings")
            checks.check("--analysis %s: frame %s's JSON warnings are the log's, once each"
                         % (mode, entry.get("frame")), isinstance(listed, list) and logged
                         and len(listed) == len(set(listed)) and set(listed) == set(logged),
                         (listed, logged))
        frame = os.path.join(folder, "mode-%s" % mode, "m_0001.exr")
        if not checks.check("--mode %s wrote its frame" % mode, os.path.isfile(frame), frame):
            return
        means[mode] = mean_luminance(frame)
    off = reports["OFF"]["frames"]
    checks.check("--analysis: one report per frame", [f["frame"] for f in off] == [1, 2],
                 [f.get("frame") for f in off])
    checks.check("--analysis: the mode asked for", [f.get("mode") for f in off] == ["OFF"] * 2
                 and reports["COMPENSATE"]["frames"][0].get("mode") == "COMPENSATE",
                 (off[0].get("mode"), reports["COMPENSATE"]["frames"][0].get("mode")))
    sources = off[0].get("sources", [])
    checks.check("--analysis: one source", len(sources) == 1, len(sources))
    if sources:
        sun = sources[0]
        checks.check("--analysis: the sun's elevation and azimuth",
                     abs(sun["elevation_deg"] - SUN_ELEVATION) < 0.5
                     and abs((sun["azimuth_deg"] - SUN_AZIMUTH + 180) % 360 - 180) < 0.5,
                     (sun["elevation_deg"], sun["azimuth_deg"]))
        checks.check("--analysis: the render of OFF is rho E_h / pi",
                     abs(means["OFF"] / (ALBEDO * e_h / math.pi) - 1) < 0.01,
                     "%.4f vs %.4f" % (means["OFF"], ALBEDO * e_h / math.pi))
        compensated = reports["COMPENSATE"]["frames"][0]
        scale = compensated.get("scale", 1.0)
        sun_h = sun["flux_lx"] / off[0].get("nits_per_unit", 1.0) * math.sin(
            math.radians(sun["elevation_deg"]))
        predicted = 1 + (scale - 1) * sun_h / e_h
        ratio = means["COMPENSATE"] / means["OFF"]
        checks.check("--mode COMPENSATE raises this underestimated sun", scale > 1.05, scale)
        checks.check("--mode COMPENSATE brightens by 1 + (scale - 1) E_sun,h / E_h",
                     abs(ratio / predicted - 1) < 0.02, "%.4f vs %.4f" % (ratio, predicted))


def case_border(checks, folder, blend, reference):
    child = batch(blend, "--border", "0.25", "0.5", "0.75", "1.0", "--frames", "2",
                  "--output", os.path.join(folder, "border", "b_####"))
    if child.status != 0:
        child.show("--border")
    checks.check("--border: exit 0", child.status == 0, child.status)
    path = os.path.join(folder, "border", "b_0002.exr")
    if not checks.check("--border wrote its frame", os.path.isfile(path), path):
        return
    image, full = pixels(path)[..., :3], pixels(reference)[..., :3]
    checks.check("--border: the image keeps its size", image.shape == full.shape,
                 (image.shape, full.shape))
    if image.shape != full.shape:
        return
    # Rows top first: Y0 = 0.5 .. Y1 = 1.0 from the bottom is the top half.
    inside = np.zeros(image.shape[:2], bool)
    inside[: HEIGHT // 2, WIDTH // 4: 3 * WIDTH // 4] = True
    checks.check("--border: black outside", np.all(image[~inside] == 0),
                 "max %.4g" % float(image[~inside].max()))
    inner = float((image[inside] @ LUMA).mean()) / float((full[inside] @ LUMA).mean())
    checks.check("--border: inside, the full render's", abs(inner - 1) < 0.02, "%.4f" % inner)


def case_failures(checks, folder, blend):
    missing = os.path.join(folder, "moved-away.exr")
    make_panorama(missing)
    broken = os.path.join(folder, "broken.blend")
    bpy.ops.wm.open_mainfile(filepath=blend)
    texture = [n for n in bpy.context.scene.world.node_tree.nodes
               if n.type == "TEX_ENVIRONMENT"][0]
    texture.image = bpy.data.images.load(missing)
    bpy.ops.wm.save_as_mainfile(filepath=broken)
    os.remove(missing)
    child = batch(broken, "--frames", "1-2", "--output", os.path.join(folder, "broken", "x_####"))
    checks.check("a missing HDRI: exit status 1", child.status == 1, child.status)
    for frame in (1, 2):
        line = re.search(r"^sunlit\.batch: frame %d FAILED.*$" % frame, child.output, re.M)
        checks.check("... frame %d's line names the frame and the file" % frame,
                     line and "moved-away.exr" in line.group(0), line and line.group(0))
    if child.status != 1:
        child.show("missing HDRI")
    child = batch(blend, "--hdri", os.path.join(folder, "nowhere.exr"))
    checks.check("--hdri of a missing file: exit 1 naming it", child.status == 1
                 and "nowhere.exr" in child.output, child.status)
    child = batch(blend, "--frames", "3-1")
    checks.check("usage error --frames 3-1: Blender exits 2 with a message",
                 child.status == 2 and "sunlit.batch: error:" in child.output, child.status)
    # The other usage errors in this process (argparse exits 2 the same way).
    import sunlit.batch

    for args in (["--mode", "SOMETIMES"], ["--samples", "0"], ["--frames", "x"],
                 ["--border", "0.5", "0", "0.2", "1"], ["--border", "0", "0", "1.5", "1"]):
        try:
            sunlit.batch.parse(args)
            status = 0
        except SystemExit as exit:
            status = exit.code
        checks.check("usage error %s: exit 2" % " ".join(args), status == 2, status)


def case_default_frames(checks, folder, blend):
    """No --frames: the scene's current frame, a still (blender -f);
    --animation: its range by its step (blender -a); --animation --frames:
    that range by the step. --output relative to the .blend file (//).
    The file has two view layers: the engine renders each (one render()
    call per layer), and each warning is still said once for the frame, as
    the JSON lists it."""
    bpy.ops.wm.open_mainfile(filepath=blend)
    scene = bpy.context.scene
    scene.frame_step = 2
    scene.frame_current = 4
    scene.view_layers.new("second")
    stepped = os.path.join(folder, "stepped.blend")
    bpy.ops.wm.save_as_mainfile(filepath=stepped)
    report = os.path.join(folder, "still.json")
    runs = (("no --frames", ["--analysis", report], "still", [4],
             "frame 4 (the scene's current frame; --animation renders its frames 1-5)"),
            ("--animation", ["--animation"], "anim", [1, 3, 5], "frames 1-5 by 2 (3 frames)"),
            ("--animation --frames 2-5", ["--animation", "--frames", "2-5"], "animrange",
             [2, 4], "frames 2-4 by 2 (2 frames)"))
    for what, options, name, frames, said in runs:
        child = batch(stepped, "--samples", "1", "--output", "//%s/r_####" % name, *options)
        if child.status != 0:
            child.show(what)
        out = os.path.join(folder, name)
        written = sorted(os.listdir(out)) if os.path.isdir(out) else []
        checks.check("%s: frames %s under // the .blend's folder, no other file" % (
            what, frames), child.status == 0 and written == [
                "r_%04d.exr" % f for f in frames], written)
        first = child.first_batch_line()
        checks.check("%s: the first line says what renders" % what,
                     first == "sunlit.batch: rendering %s, %dx%d, 1 samples, to %s"
                     % (said, WIDTH, HEIGHT, os.path.join(out, "r_####.exr")), first)
        if name != "still":
            continue
        finals = [line for line in child.progress().get(4, []) if line[0] == line[1]]
        checks.check("two view layers: both rendered (two final passes in frame 4's log)",
                     len(finals) == 2, child.progress())
        logged = check_log(checks, "two view layers", child, [4], folder)
        if checks.check("two view layers: --analysis written", os.path.isfile(report), report):
            with open(report) as f:
                listed = json.load(f)["frames"][0].get("warnings")
            checks.check("two view layers: the JSON's warnings are the log's, once each",
                         listed == logged.get(4), (listed, logged.get(4)))


def case_python_module(checks, folder, blend):
    """python -m sunlit.batch FILE.blend, the bpy module's form, with the
    add-on's folder on PYTHONPATH; and its messages."""
    env = dict(os.environ, PYTHONPATH=ADDON)
    out = os.path.join(folder, "module")
    # /usr/bin/python3: Debian's Python, which has no bpy (Blender's own
    # Python is inside the executable).
    plain = "/usr/bin/python3"
    if os.path.exists(plain):
        child = Child([plain, "-m", "sunlit.batch", blend], env, cwd=folder)
        checks.check("python -m sunlit.batch without bpy: exit 1, saying why and what to run",
                     child.status == 1 and "has no bpy module" in child.output
                     and "blender -b" in child.output, (child.status, child.output[-300:]))
    if not blender_probe.is_module():
        blender_probe.skipped("python -m sunlit.batch rendering",
                              "Debian's Blender has no bpy module for a Python of its own")
        return
    argv = [sys.executable, "-m", "sunlit.batch", blend, "--frames", "2", "--samples", "2",
            "--output", os.path.join(out, "m_####")]
    child = Child(argv, env, cwd=folder)
    if child.status != 0:
        child.show("python -m sunlit.batch")
    written = sorted(os.listdir(out)) if os.path.isdir(out) else []
    checks.check("python -m sunlit.batch FILE.blend --frames 2: exit 0, the frame written",
                 child.status == 0 and written == ["m_0002.exr"], (child.status, written))
    check_progress(checks, "python -m sunlit.batch", child, [2], 2)
    checks.check("python -m sunlit.batch: no 'module changed on disk' reload",
                 "module changed on disk" not in child.output)
    child = Child([sys.executable, "-m", "sunlit.batch", "--frames", "2"], env, cwd=folder)
    checks.check("python -m sunlit.batch without a .blend: exit 2 asking for it",
                 child.status == 2 and "name the .blend" in child.output, child.status)


def case_in_process(checks, folder, blend):
    """run() in this Blender: every override is put back afterwards."""
    import sunlit.batch

    bpy.ops.wm.open_mainfile(filepath=blend)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"  # batch forces SUNLIT, then puts this back

    def state():
        texture = [n for n in scene.world.node_tree.nodes if n.type == "TEX_ENVIRONMENT"][0]
        render = scene.render
        return (render.engine, render.filepath, render.use_border, render.border_min_x,
                render.border_max_y, scene.sunlit.samples, scene.world.sunlit.mode,
                texture.image.name, scene.frame_current,
                sorted(i.name for i in bpy.data.images if i.source == "FILE"))

    before = state()
    bright = os.path.join(folder, "bright.exr")
    args = sunlit.batch.parse(["--samples", "2", "--frames", "4", "--mode", "COMPENSATE",
                               "--hdri", bright, "--border", "0", "0", "0.5", "0.5",
                               "--output", os.path.join(folder, "inproc", "p_####")])
    lines = []

    class Out:
        def write(self, text):
            lines.append(text)

        def flush(self):
            pass

    failed = sunlit.batch.run(args, out=Out())
    checks.check("run() in process renders its frame", not failed and os.path.isfile(
        os.path.join(folder, "inproc", "p_0004.exr")), failed)
    checks.check("run() puts every setting back", state() == before, (before, state()))

    # What batch saves (the Render Result through save_render) is what
    # Blender's write_still writes, bit for bit, float and colour-managed.
    for file_format, extension in (("OPEN_EXR", ".exr"), ("PNG", ".png")):
        scene.render.image_settings.file_format = file_format
        failed = sunlit.batch.run(sunlit.batch.parse(
            ["--samples", "2", "--frames", "1", "--output",
             os.path.join(folder, "same", "batch_####")]), out=Out())
        scene.render.engine = "SUNLIT"
        scene.sunlit.samples = 2
        scene.frame_set(1)
        # A still writes to the pattern as it is (#### kept).
        scene.render.filepath = os.path.join(folder, "same", "still")
        bpy.ops.render.render(write_still=True)
        ours = os.path.join(folder, "same", "batch_0001" + extension)
        theirs = os.path.join(folder, "same", "still" + extension)
        same = (not failed and os.path.isfile(ours) and os.path.isfile(theirs)
                and np.array_equal(pixels(ours), pixels(theirs)))
        checks.check("%s: batch's saved frame equals write_still's, bit for bit" % file_format,
                     same, (failed, sorted(os.listdir(os.path.join(folder, "same")))))


def case_headless(checks, folder, blend):
    """The add-on build.sh installed, enabled in this user's preferences."""
    env = dict(os.environ)
    env.pop("SUNLIT_LIBRARY", None)  # the installed copy's own library
    out = os.path.join(folder, "headless")
    if blender_probe.is_module():
        code = ("import bpy; bpy.ops.wm.read_userpref(); "
                "bpy.ops.wm.open_mainfile(filepath=%r); s = bpy.context.scene; "
                "s.render.engine = 'SUNLIT'; s.render.filepath = %r; "
                "s.frame_start, s.frame_end = 1, 3; bpy.ops.render.render(animation=True)"
                % (blend, os.path.join(out, "a_####")))
        runs = [("bpy module: the installed add-on renders frames 1-3",
                 [sys.executable, "-c", code], [1, 2, 3])]
    else:
        blender = bpy.app.binary_path
        runs = [("blender -b file -E SUNLIT -f 1",
                 [blender, "-b", blend, "-E", "SUNLIT", "-o", os.path.join(out, "f_####"),
                  "-f", "1"], [1]),
                ("blender -b file -E SUNLIT -s 1 -e 3 -a",
                 [blender, "-b", blend, "-E", "SUNLIT", "-o", os.path.join(out, "a_####"),
                  "-s", "1", "-e", "3", "-a"], [1, 2, 3])]
    # The documented batch command, with nothing on sys.path but what the
    # installed add-on brings.
    batch_args = ["--frames", "2", "--samples", "4", "--output", os.path.join(out, "b_####")]
    if blender_probe.is_module():
        code = ("import bpy; bpy.ops.wm.read_userpref(); bpy.ops.wm.open_mainfile(filepath=%r)\n"
                "import sunlit.batch; print('sunlit.batch from ' + sunlit.batch.__file__)\n"
                "sunlit.batch.main(%r)" % (blend, batch_args))
        runs.append(("bpy module: the installed sunlit.batch", [sys.executable, "-c", code], [2]))
    else:
        runs.append(("blender -b file --python-expr 'import sunlit.batch; ...' -- ...",
                     [bpy.app.binary_path, "-b", blend, "--python-expr",
                      "import sunlit.batch; print('sunlit.batch from ' + sunlit.batch.__file__); "
                      "sunlit.batch.main()", "--"] + batch_args, [2]))
    for what, argv, frames in runs:
        child = Child(argv, env)
        prefix = "b_" if "sunlit.batch" in " ".join(argv) else "f_" if "-f" in argv else "a_"
        written = sorted(n for n in os.listdir(out) if n.startswith(prefix)) \
            if os.path.isdir(out) else []
        ok = checks.check("%s: exit 0, the frames written" % what, child.status == 0
                          and written == ["%s%04d.exr" % (prefix, f) for f in frames], written)
        if not ok:
            child.show(what)
        check_progress(checks, what, child, frames, 4 if prefix == "b_" else SAMPLES)
        if prefix == "b_":
            found = re.search(r"^sunlit\.batch from (\S+)$", child.output, re.M)
            installed = os.path.join(bpy.utils.user_resource("SCRIPTS", path="addons"), "sunlit")
            checks.check("%s: the installed copy's module" % what, found and os.path.dirname(
                found.group(1)) == installed, found and found.group(1))


def main(checks):
    errors = []
    addon_utils.enable("sunlit", default_set=False, handle_error=errors.append)
    if not checks.check("the add-on enables", not errors, errors):
        return
    with tempfile.TemporaryDirectory() as folder:
        folder = os.path.realpath(folder)
        panorama = os.path.join(folder, "sunny.exr")
        e_h = make_panorama(panorama)
        blend = build_scene(folder, panorama)
        saved = digest(blend)
        reference = case_frames_output(checks, folder, blend)
        case_samples(checks, folder, blend)
        case_hdri(checks, folder, blend, reference)
        case_mode_analysis(checks, folder, blend, e_h)
        case_border(checks, folder, blend, reference)
        case_headless(checks, folder, blend)
        checks.check("the .blend is never saved by the batch runs", digest(blend) == saved)
        case_failures(checks, folder, blend)
        case_default_frames(checks, folder, blend)
        case_python_module(checks, folder, blend)
        case_in_process(checks, folder, blend)
    addon_utils.disable("sunlit", default_set=False)


blender_probe.run(main, "batch")
