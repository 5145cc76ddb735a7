"""What a farm task spends on the world's sun analysis, and the task's
wall time (the saving of docs/farm.md, "The sun analysis, once per job"):

    PATH=/usr/bin:$PATH SUNLIT_ROOT=$PWD SUNLIT_LIBRARY=$PWD/build/libsunlit.so \\
        blender -b --factory-startup -P bench/blender/farm_task.py -- [REPEATS]

SUNLIT_ROOT names the source tree whose add-on (and tests/blender) is
used, so the same script measures an older checkout of the add-on against
a newer one. For two panoramas, the scene of tests/blender/test_farm_tiles.py
(a plane and a cube, COMPENSATE, 33 x 17 pixels, 4 samples) under its
256 x 128 sunny sky and under Blender's bundled forest.exr at its full
size (1024 x 512), it prints:

- in process, the median over REPEATS (default 15) of
  sun.lighting.world_lighting with the cache cleared: the full analysis
  (detection, the correction, the environment), and what a task does with
  the job's shared analysis installed (sunlit.farm.analysis.shared), with
  the detections each made (lighting.analysis_count);
- the library calls alone, median over REPEATS: native.detect on the
  loaded panorama, and native.rebuild_extraction from its saved sources
  and regions ("-" with an add-on that has none), and installing the
  shared analysis (analysis.shared, which turns the regions' runs back
  into pixel indices);
- through the local runner (python3 -m sunlit.farm.local, one tile, so
  one task), the median over 3 jobs of the task's own time (its
  "rendered in" line: from its start inside Blender to its renamed
  output) and of its Blender's wall time.
"""

import json
import os
import re
import statistics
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

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
repeats = int(argv[0]) if argv else 15
FOREST = "/usr/share/blender/datafiles/studiolights/world/forest.exr"
JOBS = 3

sys.argv = [sys.argv[0]]
addon_utils.enable("sunlit", default_set=False)
import test_farm_tiles as scene_of  # noqa: E402  (its module-level run is guarded)
from sunlit.farm import analysis  # noqa: E402


def median_ms(call):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(1e3 * (time.perf_counter() - start))
    return statistics.median(times)


def in_process(lighting, folder):
    """(full ms, task ms, detections of the full analyses, of the task's)."""
    world = bpy.context.scene.world

    def full():
        lighting.clear_cache()
        lighting.world_lighting(world)

    before = lighting.analysis_count()
    full_ms = median_ms(full)
    full_detections = lighting.analysis_count() - before
    saved = analysis.prepare(folder)
    records = analysis.load(saved)
    before = lighting.analysis_count()
    with analysis.shared(records):
        task_ms = median_ms(full)
    task_detections = lighting.analysis_count() - before
    lighting.clear_cache()
    return full_ms, task_ms, full_detections, task_detections, records


def library_calls(lighting, records):
    """(detect ms, rebuild ms or None, install ms) on the world's panorama."""
    from sunlit import native

    world = bpy.context.scene.world
    image = [n for n in world.node_tree.nodes if n.type == "TEX_ENVIRONMENT"][0].image
    overrides = lighting.detection_overrides(world.sunlit)
    with lighting.open_panorama(world.sunlit, image=image)[0] as loaded:
        detect_ms = median_ms(lambda: native.detect(loaded, **overrides).close())
        rebuild_ms = None
        if hasattr(native, "rebuild_extraction"):
            with native.detect(loaded, **overrides) as found:
                sources = found.sources
                regions = [found.region(i) for i in range(len(sources))]
            rebuild_ms = median_ms(lambda: native.rebuild_extraction(
                loaded, sources, regions, **overrides).close())

    def install():
        with analysis.shared(records):
            pass

    return detect_ms, rebuild_ms, median_ms(install)


def one_task_job(blend, out):
    """(the task's own s, its Blender's wall s) of a 1-tile job."""
    env = dict(os.environ, PYTHONPATH=ADDON)
    process = subprocess.run(
        ["/usr/bin/python3", "-c",
         "import json, sys; sys.path.insert(0, %r); from sunlit.farm import local; "
         "failed, t = local.run(local.parser().parse_args(sys.argv[1:]), "
         "out=open('/dev/null', 'w')); print('TIMES', json.dumps(t)); "
         "sys.exit(1 if failed else 0)" % ADDON,
         blend, "--out", out, "--samples", str(scene_of.SAMPLES),
         "--blender", bpy.app.binary_path], capture_output=True, text=True, env=env)
    if process.returncode != 0:
        print(process.stdout[-2000:], process.stderr[-2000:])
        raise SystemExit("the job %s failed" % out)
    times = json.loads(process.stdout.split("TIMES ", 1)[1])
    log = open(os.path.join(out, "logs", "task0.log")).read()
    found = re.search(r"rendered in ([0-9.]+) s", log)
    return float(found.group(1)), times["tasks"]


def main():
    from sunlit.sun import lighting

    print("farm task: Blender %s, add-on of %s, %d CPUs, %d repeats in process, %d jobs"
          % (bpy.app.version_string, ROOT, os.cpu_count(), repeats, JOBS))
    print("| panorama | full analysis ms | task's analysis ms | detections: full, task "
          "| detect ms | rebuild ms | install ms | task s | task's Blender s |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        sunny = os.path.join(folder, "sunny.exr")
        scene_of.make_panorama(sunny)
        for name, panorama in (("sunny 256 x 128", sunny), ("forest.exr 1024 x 512", FOREST)):
            here = os.path.join(folder, name.split()[0])
            os.makedirs(here)
            blend = scene_of.build_scene(here, panorama)
            full_ms, task_ms, full_n, task_n, records = in_process(lighting,
                                                                   os.path.join(here, "job"))
            detect_ms, rebuild_ms, install_ms = library_calls(lighting, records)
            runs = [one_task_job(blend, os.path.join(here, "run%d" % k)) for k in range(JOBS)]
            print("| %s | %.2f | %.2f | %d, %d | %.3f | %s | %.3f | %.2f | %.2f |"
                  % (name, full_ms, task_ms, full_n, task_n, detect_ms,
                     "-" if rebuild_ms is None else "%.3f" % rebuild_ms, install_ms,
                     statistics.median(r[0] for r in runs),
                     statistics.median(r[1] for r in runs)), flush=True)
            bpy.ops.wm.read_factory_settings(use_empty=True)
            addon_utils.enable("sunlit", default_set=False)


main()
