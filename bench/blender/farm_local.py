"""Wall time of the farm's local runner against the tile count (the table
of docs/farm.md):

    PATH=/usr/bin:$PATH SUNLIT_ROOT=$PWD blender -b --factory-startup \\
        -P bench/blender/farm_local.py -- [WIDTH HEIGHT SAMPLES TILES...]

Builds the scene of tests/blender/test_farm_tiles.py (a plane and a cube
under a sunny sky, COMPENSATE) at WIDTH x HEIGHT (default 480 x 270),
then runs `python3 -m sunlit.farm.local` once per tile count (default 1 2
4 8) into a fresh folder, each with SAMPLES samples (default 64), and
prints one row per run: tiles, wall time, the prepare step (one Blender
reading the file and analysing the sun), the tasks, the merge; and
whether the merged image equals the 1-tile render bit for bit."""

import os
import subprocess
import sys
import tempfile
import time

import bpy

ROOT = os.path.abspath(os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(__file__),
                                                                  "..", "..")))
ADDON = os.path.join(ROOT, "addon")
sys.path[:0] = [ADDON, os.path.join(ROOT, "tests", "blender")]
import addon_utils  # noqa: E402
import numpy as np  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
width, height, samples = (int(v) for v in (argv[:3] or (480, 270, 64)))
counts = [int(v) for v in argv[3:]] or [1, 2, 4, 8]

sys.argv = [sys.argv[0]]
addon_utils.enable("sunlit", default_set=False)
import test_farm_tiles as scene_of  # noqa: E402  (its module-level run is guarded below)

with tempfile.TemporaryDirectory() as folder:
    panorama = os.path.join(folder, "sunny.exr")
    scene_of.make_panorama(panorama, width=1024)
    blend = scene_of.build_scene(folder, panorama, width, height)
    print("farm local: %d x %d, %d samples, %d CPUs, Blender %s"
          % (width, height, samples, os.cpu_count(), bpy.app.version_string))
    print("| tiles | wall s | prepare s | tasks s | merge s | equals 1 tile |")
    print("|---|---|---|---|---|---|")
    first = None
    for count in counts:
        out = os.path.join(folder, "tiles%d" % count)
        start = time.monotonic()
        process = subprocess.run(
            ["/usr/bin/python3", "-c",
             "import json, sys; sys.path.insert(0, %r); from sunlit.farm import local; "
             "failed, t = local.run(local.parser().parse_args(sys.argv[1:]), "
             "out=open('/dev/null', 'w')); print('TIMES', json.dumps(t)); "
             "sys.exit(1 if failed else 0)" % ADDON,
             blend, "--out", out, "--tiles", str(count), "--samples", str(samples),
             "--blender", bpy.app.binary_path], capture_output=True, text=True)
        wall = time.monotonic() - start
        if process.returncode != 0:
            print(process.stdout[-2000:], process.stderr[-2000:])
            raise SystemExit("the run with %d tiles failed" % count)
        import json
        times = json.loads(process.stdout.split("TIMES ", 1)[1])
        from sunlit import native
        pixels = native.Image.load(os.path.join(out, "scene.exr")).to_array()
        first = pixels if first is None else first
        same = np.array_equal(pixels.view(np.uint32), first.view(np.uint32))
        print("| %d | %.1f | %.1f | %.1f | %.2f | %s |" % (count, wall, times["prepare"],
                                                          times["tasks"], times["merge"],
                                                          "yes" if same else "NO"), flush=True)
