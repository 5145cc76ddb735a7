"""Wall time of a farm job through Slurm against the tile count (the table
of docs/farm.md, "Measured: through Slurm"):

    PATH=/usr/bin:$PATH SUNLIT_ROOT=$PWD blender -b --factory-startup \\
        -P bench/blender/farm_slurm.py -- [WIDTH HEIGHT SAMPLES CPUS TILES...]

Starts the one-node cluster of the tests (tests/blender/slurm_cluster.py:
this machine, CPUs = nproc), builds the scene of test_farm_tiles.py at
WIDTH x HEIGHT (default 480 x 270), then for each tile count (default
1 2 4) submits a fresh job with SAMPLES samples (default 64) and
--cpus-per-task CPUS (default 1: as many tasks at once as the node has
CPUs, each rendering on that many threads) and waits for it. Prints one
row per job: tiles, the submission (a Blender here checks the file and
analyses the sun, then sbatch), the time from submission to the end of
the merge, the whole, the sum of the tasks' own Blender times, and
whether the merged image equals the 1-tile render bit for bit, and the
machine's 1-minute load average at the end (others share it)."""

import glob
import json
import os
import re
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
width, height, samples, cpus = (int(v) for v in (argv[:4] or (480, 270, 64, 1)))
counts = [int(v) for v in argv[4:]] or [1, 2, 4]

sys.argv = [sys.argv[0]]
addon_utils.enable("sunlit", default_set=False)
import slurm_cluster  # noqa: E402
import test_farm_tiles as scene_of  # noqa: E402
from sunlit.farm import slurm  # noqa: E402

PYTHON = "/usr/bin/python3"


def task_seconds(out):
    """The sum of 'rendered in S s' over the job's task logs: each task's
    render inside its Blender (not the Blender's start)."""
    total = 0.0
    for path in glob.glob(os.path.join(out, "logs", "task*.log")):
        total += sum(float(s) for s in re.findall(r"rendered in ([0-9.]+) s", open(path).read()))
    return total


with tempfile.TemporaryDirectory() as folder, slurm_cluster.Cluster() as cluster:
    os.chmod(folder, 0o755)
    env = dict(cluster.env, PYTHONPATH=ADDON)
    panorama = os.path.join(folder, "sunny.exr")
    scene_of.make_panorama(panorama, width=1024)
    blend = scene_of.build_scene(folder, panorama, width, height)
    print("farm on Slurm: %d x %d, %d samples, one node of %d CPUs, --cpus-per-task %d, "
          "Blender %s" % (width, height, samples, cluster.cpus, cpus, bpy.app.version_string))
    print("| tiles | submit s | queue to merged s | wall s | tasks' renders s | "
          "equals 1 tile | load average |")
    print("|---|---|---|---|---|---|---|")
    first = None
    for count in counts:
        out = os.path.join(folder, "tiles%d" % count)
        start = time.monotonic()
        process = subprocess.run(
            [PYTHON, "-m", "sunlit.farm", "submit", blend, "--out", out, "--tiles", str(count),
             "--samples", str(samples), "--cpus-per-task", str(cpus), "--blender",
             bpy.app.binary_path, "--python", PYTHON], capture_output=True, text=True, env=env)
        submitted = time.monotonic()
        if process.returncode != 0:
            print(process.stdout[-2000:], process.stderr[-2000:])
            raise SystemExit("the %d-tile submission failed" % count)
        record = json.load(open(os.path.join(out, "slurm.json")))
        slurm.wait([record["array"], record["after"]], poll_s=0.2, env=env)
        end = time.monotonic()
        report = json.load(open(os.path.join(out, "summary.json")))
        if not report["complete"]:
            raise SystemExit("the %d-tile job failed: %s" % (count, report["failed"]))
        merged = os.path.join(out, "scene.exr")
        first = first or merged
        print("| %d | %.1f | %.1f | %.1f | %.1f | %s | %.1f |" % (
            count, submitted - start, end - submitted, end - start, task_seconds(out),
            "yes" if scene_of.equal(merged, first) else "NO", os.getloadavg()[0]), flush=True)
