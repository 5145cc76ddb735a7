"""Run inside Blender (tests/blender/run.py runs it under both lanes):
    blender -b --factory-startup --python-exit-code 1 -P this
    VENV/bin/python this                        (the bpy module)

The farm's local runner (python3 -m sunlit.farm.local; the merge is the
`sunlit` executable's), its tasks in child Blenders of the same
kind as this one, on a saved .blend: a white plane and a cube seen from
above under a sky with a sun disc, the world in COMPENSATE (a sun scale
other than 1), 33 x 17 pixels (odd), 4 samples.

- a 4-tile still through the tasks and the merge equals sunlit.batch's
  single render of the whole image (which analysed the world itself), bit
  for bit, and so does a 1-tile job; the PNG is written beside the EXR;
- the sun analysis is saved once (DIR/analysis.json), with each source's
  region, and every task rebuilds its extraction and takes its correction
  from it: 0 detections and 0 corrections in each task; the file loads
  back equal, float for float, to an analysis made in this process;
- installed here, the shared analysis gives the same environment (lights,
  lookups) with no detection; a changed setting (another key) is analysed
  in full;
- a 3-frame animation writes <name>_0001.exr .. <name>_0003.exr, each
  equal to sunlit.batch's render of that frame;
- a rerun after deleting one tile renders only that tile (3 skipped, with
  no Blender started for them);
- a truncated tile is detected, rendered again, and the merge is exact
  again;
- the outputs go to DIR only (the .blend's own output folder stays empty).
"""

# tests/blender/run.py runs this in a process of its own, not a shared one:
OWN_PROCESS = "it runs the farm's local runner, whose tasks are child Blenders"
# tests/blender/run.py runs it under one lane:
LANE_INDEPENDENT = "the local runner is the farm's Python; test_farm_slurm runs lanes' tasks"

import math
import os
import re
import shutil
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
from sunlit.farm import analysis  # noqa: E402

WIDTH, HEIGHT, SAMPLES, TILES = 33, 17, 4, 4
# The runner needs the standard library only (its merge is the sunlit
# executable's); Debian's Python.
PYTHON = "/usr/bin/python3"


def make_panorama(path, width=256):
    """Sky 1 over ground 0.2 with a sun disc of 2 degrees at elevation 40."""
    height = width // 2
    v = (np.arange(height) + 0.5) / height
    u = (np.arange(width) + 0.5) / width
    elevation = (np.pi * (0.5 - v))[:, None]
    phi = (2 * np.pi * (0.5 - u))[None, :]
    e, a = math.radians(40.0), math.radians(60.0)
    centre = (math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e))
    dot = (np.cos(elevation) * np.cos(phi) * centre[0]
           + np.cos(elevation) * np.sin(phi) * centre[1] + np.sin(elevation) * centre[2])
    rgb = np.where(elevation > 0, 1.0, 0.2) * np.ones((height, width))
    rgb = rgb + (dot >= math.cos(math.radians(2.0))) * 2000.0
    native.Image.from_array(np.repeat(rgb[..., None], 3, axis=2).astype(np.float32)) \
        .write_exr(path)


def build_scene(folder, panorama, width=WIDTH, height=HEIGHT):
    scene = bpy.context.scene
    blender_probe.white_plane_from_above(0.8)
    bpy.ops.mesh.primitive_cube_add(size=0.3, location=(0.1, -0.05, 0.15))
    blender_probe.show_world(panorama, 30.0, name="farm-world")
    scene.render.engine = "SUNLIT"
    scene.sunlit.samples = 64  # the job's --samples overrides it
    scene.sunlit.max_bounces = 1
    scene.sunlit.seed = 3
    scene.world.sunlit.mode = "COMPENSATE"
    # The uniform sky fits CIE type 5, an overcast one, under which the
    # default Fitted sky ratio asks for no direct sun (no_sun_target): the
    # IES clear ratio gives the correction a scale other than 1.
    scene.world.sunlit.compensation_ratio = "IES"
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"  # the farm writes EXR whatever
    os.makedirs(os.path.join(folder, "own-output"))
    scene.render.filepath = os.path.join(folder, "own-output", "frame-")
    scene.frame_start, scene.frame_end, scene.frame_current = 1, 5, 2
    path = os.path.join(folder, "scene.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    return path


def program():
    return bpy.app.binary_path or sys.executable


def farm(blend, out, *args):
    """The local runner: (exit status, output)."""
    env = dict(os.environ, PYTHONPATH=ADDON)
    process = subprocess.run([PYTHON, "-m", "sunlit.farm.local", blend, "--out", out,
                              "--samples", str(SAMPLES), "--blender", program()] + list(args),
                             capture_output=True, text=True, stdin=subprocess.DEVNULL, env=env,
                             timeout=900)
    output = process.stdout + process.stderr
    print("---- farm %s: exit %d\n%s----" % (" ".join(args), process.returncode, output[-3000:]))
    return process.returncode, output


def references(blend, folder, first, last):
    """sunlit.batch's renders of the whole frames first..last, in one child
    Blender that analyses the world itself; {frame: path of its EXR}."""
    expr = ("import sys; sys.path.insert(0, %r); import bpy, sunlit.batch; "
            "s = bpy.context.scene.render.image_settings; s.file_format = 'OPEN_EXR'; "
            "s.color_depth = '32'; sunlit.batch.main()" % ADDON)
    pattern = os.path.join(folder, "reference_####")
    argv = blender_probe.blender_argv(blend=blend, expr=expr, args=[
        "--frames", "%d-%d" % (first, last), "--samples", str(SAMPLES), "--output", pattern])
    process = subprocess.run(argv, capture_output=True, text=True, stdin=subprocess.DEVNULL,
                             env=dict(os.environ, PATH="/usr/bin:" + os.environ.get("PATH", "")),
                             timeout=300)
    paths = {f: os.path.join(folder, "reference_%04d.exr" % f) for f in range(first, last + 1)}
    if process.returncode != 0 or not all(map(os.path.isfile, paths.values())):
        print(process.stdout[-3000:], process.stderr[-3000:])
        raise RuntimeError("the reference renders of frames %d-%d failed" % (first, last))
    return paths


def reference(blend, folder, frame):
    """sunlit.batch's render of the whole frame: the path of its EXR."""
    return references(blend, folder, frame, frame)[frame]


def pixels(path):
    return native.Image.load(path).to_array()


def equal(a, b):
    x, y = pixels(a), pixels(b)
    return x.shape == y.shape and np.array_equal(x.view(np.uint32), y.view(np.uint32))


def counts(output):
    """[(detections, corrections, shared)] of each task that rendered."""
    return re.findall(r"(\d+) detection\(s\), (\d+) correction\(s\) computed, shared "
                      r"analysis: (\w+)", output)


def logs(out):
    folder = os.path.join(out, "logs")
    return "".join(open(os.path.join(folder, n)).read() for n in sorted(os.listdir(folder))
                   if n.startswith("task"))


def environment_probe(environment):
    """What an environment lights with: its lights and a few lookups, for
    an exact comparison."""
    directions = [(0.3, 0.2, 0.93), (-0.5, 0.4, 0.2), (0.0, 0.0, 1.0), (0.6, -0.7, -0.1)]
    directions += [light["direction"] for light in environment.lights]
    samples = [environment.sample(u1, u2) for u1 in (0.1, 0.5, 0.93) for u2 in (0.2, 0.77)]
    return (environment.lights,
            [environment.eval(d, camera_ray=camera).tolist() for d in directions
             for camera in (0, 1)],
            [environment.pdf(d) for d in directions],
            [(d.tolist(), rgb.tolist(), pdf) for d, rgb, pdf in samples])


def check_shared_in_process(c, lighting, saved):
    """The shared analysis installed here: no detection, no correction, the
    same lights and lookups as the full analysis; another key (a changed
    setting) is analysed in full."""
    world = bpy.context.scene.world
    lighting.clear_cache()
    full = environment_probe(lighting.world_lighting(world).environment)
    detections, corrections = lighting.analysis_count(), lighting.correction_count()
    with analysis.shared(saved):
        rebuilt = lighting.world_lighting(world)
        c("shared in process: no detection and no correction",
          (lighting.analysis_count(), lighting.correction_count()) == (detections, corrections),
          (lighting.analysis_count() - detections, lighting.correction_count() - corrections))
        c("shared in process: the same lights and lookups as the full analysis",
          analysis.same(environment_probe(rebuilt.environment), full))
        world.sunlit.t1_factor += 1.0  # another key: the shared record does not apply
        lighting.world_lighting(world)
        c("shared in process: a changed setting is analysed in full",
          (lighting.analysis_count(), lighting.correction_count()) ==
          (detections + 1, corrections + 1))
        world.sunlit.t1_factor -= 1.0
    lighting.clear_cache()


def main(checks):
    c = checks.check
    addon_utils.enable("sunlit", default_set=False)
    with tempfile.TemporaryDirectory() as folder:
        folder = os.path.realpath(folder)
        panorama = os.path.join(folder, "sunny.exr")
        make_panorama(panorama)
        blend = build_scene(folder, panorama)
        made = references(blend, folder, 2, 3)
        single = made[2]
        c("the reference renders differ across the image (a meaningful comparison)",
          np.unique(pixels(single)[..., 0]).size > 20)

        # A 4-tile still.
        still = os.path.join(folder, "still")
        status, _ = farm(blend, still, "--tiles", str(TILES))
        merged = os.path.join(still, "scene.exr")
        c("4 tiles: the runner exits 0", status == 0, status)
        c("4 tiles: the merged EXR equals the single render bit for bit",
          os.path.isfile(merged) and equal(merged, single))
        c("4 tiles: the PNG is written beside it", os.path.isfile(os.path.join(still,
                                                                             "scene.png")))
        tiles = sorted(os.listdir(os.path.join(still, "tiles"))) \
            if os.path.isdir(os.path.join(still, "tiles")) else []
        c("4 tiles: four tile files", tiles == ["scene_t%d.exr" % k for k in range(TILES)],
          tiles)
        found = counts(logs(still))
        c("4 tiles: each task rebuilt its extraction and took its correction from the shared "
          "analysis (0 detections, 0 corrections)",
          len(found) == TILES and all(n == ("0", "0", "used") for n in found), found)
        c("4 tiles: the .blend's own output folder stays empty",
          os.listdir(os.path.join(folder, "own-output")) == [])
        c("no temporary files are left",
          os.path.isdir(os.path.join(still, ".parts")) and
          not [n for n in os.listdir(still) if "partial" in n or n.startswith(".sunlit-")]
          and not os.listdir(os.path.join(still, ".parts")))

        # The shared analysis: lossless against one made here.
        saved = analysis.load(os.path.join(still, "analysis.json"))
        bpy.ops.wm.open_mainfile(filepath=blend)
        addon_utils.enable("sunlit", default_set=False)
        from sunlit.sun import lighting
        lighting.clear_cache()
        records = []
        lighting._recorder = records
        try:
            lighting.world_lighting(bpy.context.scene.world)
        finally:
            lighting._recorder = None
        here = {r[0]: r[1:] for r in map(analysis.saved_record, records)}
        c("the shared analysis has the world's one panorama", len(saved) == 1, len(saved))
        c("the shared analysis loads back equal to this process's, float for float",
          here.keys() == saved.keys() and all(analysis.same(list(here[k]), list(saved[k]))
                                               for k in here))
        scale = next(iter(saved.values()))[0] if saved else None
        c("the correction's scale is not 1 (COMPENSATE acts)", scale not in (None, 1.0), scale)
        regions = next(iter(saved.values()))[4] if saved else []
        c("the shared analysis holds one region per source, as runs",
          saved and len(regions) == len(next(iter(saved.values()))[3]) and
          all(len(r) >= 2 for r in regions), regions)
        check_shared_in_process(c, lighting, saved)

        # A 1-tile still: the whole image through one task.
        whole = os.path.join(folder, "whole")
        status, _ = farm(blend, whole)
        c("1 tile: the task's render equals the single render bit for bit",
          status == 0 and equal(os.path.join(whole, "scene.exr"), single))

        # Rerun after deleting one tile.
        for path in (os.path.join(still, "tiles", "scene_t2.exr"), merged):
            if os.path.exists(path):
                os.unlink(path)
        status, output = farm(blend, still, "--tiles", str(TILES))
        c("rerun: only the deleted tile is rendered",
          status == 0 and "1 task(s) rendered, 3 skipped" in output, output[-300:])
        c("rerun: no Blender is started for the whole tiles (their logs are the first run's)",
          not any("skipped" in open(os.path.join(still, "logs", "task%d.log" % k)).read()
                  for k in (0, 1, 3)))
        c("rerun: the merge is exact again", os.path.isfile(merged) and equal(merged, single))

        # A truncated tile.
        tile = os.path.join(still, "tiles", "scene_t1.exr")
        with open(tile, "ab") as f:  # opened without emptying it
            f.truncate(os.path.getsize(tile) // 2)
        status, output = farm(blend, still, "--tiles", str(TILES))
        text = open(os.path.join(still, "logs", "task1.log")).read()
        c("truncated tile: detected and rendered again",
          status == 0 and "rendering it again" in text and
          "1 task(s) rendered, 3 skipped" in output, output[-300:])
        c("truncated tile: the merge is exact again", equal(merged, single))

        # A 3-frame animation.
        animation = os.path.join(folder, "animation")
        status, _ = farm(blend, animation, "--frames", "1-3")
        names = sorted(n for n in os.listdir(animation) if n.endswith(".exr"))
        c("animation: <name>_<frame>.exr for frames 1 to 3",
          status == 0 and names == ["scene_0001.exr", "scene_0002.exr", "scene_0003.exr"],
          names)
        c("animation: frame 2 equals the single render",
          equal(os.path.join(animation, "scene_0002.exr"), single))
        c("animation: frame 3 equals sunlit.batch's frame 3",
          equal(os.path.join(animation, "scene_0003.exr"), made[3]))
        addon_utils.disable("sunlit", default_set=False)


if __name__ == "__main__":  # bench/blender/farm_local.py imports the scene
    blender_probe.run(main, "farm tiles")
