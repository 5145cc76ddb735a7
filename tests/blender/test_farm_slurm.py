"""Run inside Blender (tests/blender/run.py runs it under both lanes):
    blender -b --factory-startup --python-exit-code 1 -P this
    VENV/bin/python this                        (the bpy module)

`sunlit farm` (the C CLI, $SUNLIT_CLI, handing over to python3 -m
sunlit.farm) through a one-node Slurm cluster that the test starts on
this machine (slurm_cluster.py: munged, slurmctld and slurmd with a
throw-away configuration, stopped at the end), on the scene of
test_farm_tiles.py (33 x 17 pixels, 4 samples). The render farm runs with
a `python3` first on PATH that has neither OpenImageIO nor numpy (a venv
the test makes without pip): `sunlit farm` runs it, submit's default
--python is it, and so every task and the merge run it. The tasks' Blender
is this lane's: Debian's `blender -b`, or under the bpy module the lane's
Python with `import bpy`.

- a .blend with four problems (engine, camera, a missing HDRI behind a
  '//' path, a missing BRDF file) is refused before anything is queued,
  exit 2, every problem named, DIR not created;
- a 4-tile still: one task held (SUNLIT_FARM_TEST_FAULTS) is stopped mid-
  run with scancel <array>_<index>; the summary names it as cancelled and
  the merge names its missing tile; status exits 1; a resubmission queues
  only that task, leaves the other tiles untouched (same modification
  times), and its merged still equals sunlit.batch's single render bit
  for bit, the PNG beside it;
- a 3-frame animation with one task failing once (retried by requeueing
  itself, then rendered) and one failing every time: --wait exits 1 and
  names that frame with its reason after 2 attempts; frames 1 and 2 equal
  sunlit.batch's renders; a resubmission renders only frame 3, equal to
  sunlit.batch's, and exits 0; status of the whole job exits 0;
- `sunlit farm cancel DIR` empties the queue of a job;
- the HDRI library survey, `sunlit farm analyze --wait`, on three maps (a
  clear sky, an overcast one, a truncated file): one array element per
  map and the gather, the same survey as the local runner's, and a
  resubmission queueing only the failed map and one whose overlay went
  missing. It runs no Blender, so one lane makes it
  (blender_probe.lane_independent_checks).

Without root or without Slurm and munge the test fails under CI (CI set),
unless Slurm cannot be had: its packages missing and Debian's archive out
of reach (probed); otherwise, and then, it says loudly that it is skipped
(a SKIPPED: line, which tests/blender/run.py lists at the end)."""

# tests/blender/run.py runs this in a process of its own, not a shared one:
OWN_PROCESS = "it starts a Slurm cluster whose jobs are child Blenders"

import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import bpy

ROOT = os.path.abspath(os.environ.get("SUNLIT_ROOT",
                                      os.path.join(os.path.dirname(__file__), "..", "..")))
ADDON = os.path.join(ROOT, "addon")
sys.path.insert(0, ADDON)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import addon_utils  # noqa: E402
import blender_probe  # noqa: E402
import slurm_cluster  # noqa: E402
import test_farm_tiles as tiles_test  # noqa: E402  (its own run is guarded)
from sunlit.farm import slurm, worker  # noqa: E402

SAMPLES, TILES = tiles_test.SAMPLES, 4
# Debian's Python, with numpy: the HDRI survey's gather computes the IES
# ratio through the library's binding.
PYTHON = "/usr/bin/python3"
TIMEOUT_S = 180


def bare_python(folder):
    """A venv made without pip: a python3 with the standard library only
    (its site-packages empty, the system's not visible)."""
    venv = os.path.join(folder, "bare-python")
    subprocess.run([PYTHON, "-m", "venv", "--without-pip", venv], check=True,
                   capture_output=True)
    return os.path.join(venv, "bin")


def farm_command():
    cli = os.environ.get("SUNLIT_CLI") or os.path.join(ROOT, "build", "sunlit")
    if os.path.isfile(cli):
        return [cli, "farm"]
    return [PYTHON, "-m", "sunlit.farm"]


class Farm:
    """`sunlit farm` in the cluster's environment. path_first: a folder put
    first on PATH, whose python3 `sunlit farm` then runs (SUNLIT_PYTHON
    unset); without it, Debian's Python."""

    def __init__(self, cluster, path_first=None):
        self.env = dict(cluster.env, PYTHONPATH=ADDON)
        self.python = PYTHON
        if path_first:
            self.env["PATH"] = os.pathsep.join([path_first, self.env.get("PATH", "")])
            self.env.pop("SUNLIT_PYTHON", None)
            self.python = None  # submit's default: the Python running it
        else:
            self.env["SUNLIT_PYTHON"] = PYTHON
        for name in (worker.FAULTS_VARIABLE, "SUNLIT_CLI"):
            self.env.pop(name, None)  # `sunlit farm` sets SUNLIT_CLI to itself

    def run(self, *args, faults=None):
        env = dict(self.env)
        if faults:
            env[worker.FAULTS_VARIABLE] = faults
        process = subprocess.run(farm_command() + list(args), capture_output=True, text=True,
                                 stdin=subprocess.DEVNULL, env=env, timeout=TIMEOUT_S)
        output = process.stdout + process.stderr
        print("---- sunlit farm %s: exit %d\n%s----" % (" ".join(args), process.returncode,
                                                      output[-2500:]))
        return process.returncode, output

    def submit(self, blend, out, *args, faults=None):
        python = ["--python", self.python] if self.python else []
        return self.run("submit", blend, "--out", out, "--samples", str(SAMPLES),
                        "--blender", tiles_test.program(), *python, *args, faults=faults)

    def wait(self, out):
        record = json.load(open(os.path.join(out, "slurm.json")))
        ids = [j for j in (record["array"], record["after"]) if j]
        return slurm.wait(ids, poll_s=0.5, env=self.env, timeout_s=TIMEOUT_S)


def wait_until(condition, timeout_s=60.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.2)
    return False


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def broken_scene(folder):
    """The test scene saved with four problems."""
    folder = os.path.join(folder, "broken")
    os.makedirs(folder)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("sunlit", default_set=False)
    panorama = os.path.join(folder, "gone.exr")
    tiles_test.make_panorama(panorama, width=64)
    blend = tiles_test.build_scene(folder, panorama)
    scene = bpy.context.scene
    image = [n for n in scene.world.node_tree.nodes if n.type == "TEX_ENVIRONMENT"][0].image
    image.filepath = "//maps/gone.exr"  # relative, and missing
    scene.render.engine = "CYCLES"
    bpy.data.objects.remove(scene.camera)
    material = bpy.data.materials.new("paint")
    material.sunlit.kind = "TABULAR"
    material.sunlit.brdf_path = "//brdf/paint.ddr"
    [o for o in scene.objects if o.type == "MESH"][0].data.materials.append(material)
    path = os.path.join(folder, "broken.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    os.unlink(panorama)
    return path


class Phases:
    """Prints each phase's seconds (a report for finding the slow parts,
    never a verdict)."""

    def __init__(self):
        self.last = time.monotonic()

    def __call__(self, name):
        now = time.monotonic()
        print("phase %-34s %6.1f s" % (name, now - self.last), flush=True)
        self.last = now


def mtimes(paths):
    return {p: os.stat(p).st_mtime_ns for p in paths}


def cluster_checks(c, folder, cluster):
    bare = bare_python(folder)
    for module in ("OpenImageIO", "numpy"):
        found = subprocess.run([os.path.join(bare, "python3"), "-c", "import " + module],
                               capture_output=True).returncode == 0
        c("the python3 first on PATH cannot import %s" % module, not found)
    farm = Farm(cluster, path_first=bare)
    panorama = os.path.join(folder, "sunny.exr")
    tiles_test.make_panorama(panorama)
    blend = tiles_test.build_scene(folder, panorama)
    phase = Phases()
    made = tiles_test.references(blend, folder, 1, 3)
    single = made[2]
    phase("the scene and its reference renders")

    # The check before anything is queued.
    broken = broken_scene(folder)
    out = os.path.join(folder, "broken-job")
    status, output = farm.submit(broken, out, "--tiles", "2")
    c("check: a broken .blend is refused with exit 2", status == 2, status)
    for what, text in (("the engine", "not Sunlit"), ("the camera", "has no camera"),
                       ("the HDRI", "gone.exr"), ("the BRDF file", "paint.ddr")):
        c("check: %s is named" % what, text in output)
    c("check: the relative HDRI path is resolved against the .blend's folder",
      os.path.join(folder, "broken", "maps", "gone.exr") in output)
    c("check: nothing is written (DIR not created)", not os.path.exists(out))
    queued = subprocess.run(["squeue", "--noheader", "--states=all"], capture_output=True,
                            text=True, env=farm.env).stdout.strip()
    c("check: nothing is queued", queued == "", queued)
    phase("the refused .blend")

    # A 4-tile still; one task stopped mid-run with scancel.
    still = os.path.join(folder, "still")
    status, output = farm.submit(blend, still, "--tiles", str(TILES), faults="0:hold:120")
    record = read_json(os.path.join(still, "slurm.json")) or {}
    c("still: submitted (exit 0), one array of 4 and a job after it",
      status == 0 and record.get("array_spec") == "0-3" and record.get("after"), record)
    c("still: job.json and analysis.json are in DIR",
      all(os.path.isfile(os.path.join(still, n)) for n in ("job.json", "analysis.json")))
    held = wait_until(lambda: "holding" in open(os.path.join(still, "logs", "task0.log")).read()
                      if os.path.isfile(os.path.join(still, "logs", "task0.log")) else False)
    c("still: task 0 is running", held)
    subprocess.run(["scancel", "%s_0" % record.get("array")], env=farm.env, check=False)
    c("still: the job ends after the scancel", farm.wait(still))
    report = read_json(os.path.join(still, "summary.json")) or {}
    failed = report.get("failed", [])
    c("still: the summary names task 0 (tile 0) as cancelled",
      [(f["index"], f["tile"], f["state"]) for f in failed] == [(0, 0, "cancelled")], failed)
    c("still: the merge names the missing tile",
      any("scene_t0.exr" in m["reason"] for m in report.get("merge_failed", [])),
      report.get("merge_failed"))
    phase("still: submit, hold, scancel")
    status, output = farm.run("status", still)
    c("still: status exits 1 and names the cancelled task",
      status == 1 and "task 0 (frame 2, tile 0): cancelled, attempt 1: cancelled (SIGTERM)"
      in output)
    others = [os.path.join(still, "tiles", "scene_t%d.exr" % k) for k in range(1, TILES)]
    before = mtimes(others) if all(os.path.isfile(p) for p in others) else {}
    c("still: the other three tiles were rendered", len(before) == 3)
    status, output = farm.submit(blend, still, "--tiles", str(TILES), "--wait")
    record = read_json(os.path.join(still, "slurm.json")) or {}
    c("still: the resubmission queues task 0 only and exits 0 (--wait)",
      status == 0 and record.get("array_spec") == "0", record.get("array_spec"))
    c("still: the finished tiles are not rendered again (same modification times)",
      before and mtimes(others) == before)
    merged = os.path.join(still, "scene.exr")
    c("still: the merged EXR equals the single render bit for bit",
      os.path.isfile(merged) and tiles_test.equal(merged, single))
    c("still: the PNG is beside it", os.path.isfile(os.path.join(still, "scene.png")))
    job = read_json(os.path.join(still, "job.json")) or {}
    c("still: the job names the sunlit program that merged it (the one submit ran)",
      job.get("sunlit") == os.path.realpath(farm_command()[0]), job.get("sunlit"))
    task_command = (read_json(os.path.join(still, "slurm.json")) or {}).get("task_command", [])
    c("still: the tasks ran the python3 first on PATH (the venv)",
      task_command[:1] == [os.path.join(bare, "python3")], task_command[:1])
    c("still: the summary is complete",
      (read_json(os.path.join(still, "summary.json")) or {}).get("complete") is True)
    c("still: the .blend's own output folder stays empty",
      os.listdir(os.path.join(folder, "own-output")) == [])
    # The add-on is registered before a task's Blender reads the .blend.
    logs = [os.path.join(still, "logs", n) for n in os.listdir(os.path.join(still, "logs"))
            if n.endswith(".log")]
    unknown = [os.path.basename(p) for p in logs if "not available" in open(p).read()]
    c("still: no task log says the file's engine is not available",
      logs and not unknown, "%d logs; %s" % (len(logs), unknown))

    phase("still: status, resubmission")

    # A 3-frame animation: a task that fails once, one that always fails.
    animation = os.path.join(folder, "animation")
    start = time.monotonic()
    status, output = farm.submit(blend, animation, "--frames", "1-3", "--retries", "1",
                                 "--wait", faults="1:fail:1,2:fail")
    seconds = time.monotonic() - start
    c("animation: --wait exits 1 when a task failed", status == 1, status)
    c("animation: the failed frame is named with its reason",
      "FAILED task 2 (frame 3): failing on purpose, attempt 2" in output)
    report = read_json(os.path.join(animation, "summary.json")) or {}
    c("animation: summary.json names task 2 after 2 attempts",
      [(f["index"], f["frame"], f["attempts"]) for f in report.get("failed", [])]
      == [(2, 3, 2)], report.get("failed"))
    log = open(os.path.join(animation, "logs", "task1.log")).read()
    c("animation: task 1 failed once, was requeued and rendered on its second attempt",
      "requeued for attempt 2" in log and "attempt 2" in log and "rendered in" in log)
    names = sorted(n for n in os.listdir(animation) if n.endswith(".exr"))
    c("animation: frames 1 and 2 are written", names == ["scene_0001.exr", "scene_0002.exr"],
      names)
    c("animation: frame 2 equals the single render",
      tiles_test.equal(os.path.join(animation, "scene_0002.exr"), single))
    c("animation: frame 1 equals sunlit.batch's frame 1",
      tiles_test.equal(os.path.join(animation, "scene_0001.exr"), made[1]))
    print("animation with two retries: %.1f s" % seconds)
    status, output = farm.submit(blend, animation, "--frames", "1-3", "--wait")
    record = read_json(os.path.join(animation, "slurm.json")) or {}
    c("animation: the resubmission renders frame 3 only and exits 0",
      status == 0 and record.get("array_spec") == "2", (status, record.get("array_spec")))
    c("animation: frame 3 equals sunlit.batch's frame 3",
      tiles_test.equal(os.path.join(animation, "scene_0003.exr"), made[3]))
    status, output = farm.run("status", animation)
    c("animation: status of the finished job exits 0", status == 0 and "3 done" in output,
      status)
    phase("animation: retries, resubmission")

    # cancel.
    stopped = os.path.join(folder, "stopped")
    status, _ = farm.submit(blend, stopped, faults="0:hold:120")
    c("cancel: submitted", status == 0)
    wait_until(lambda: (read_json(os.path.join(stopped, "state", "task0.json")) or {})
               .get("state") == "running")
    status, output = farm.run("cancel", stopped)
    c("cancel: exits 0 naming the jobs", status == 0 and "cancelled Slurm job" in output)
    c("cancel: the queue empties", farm.wait(stopped))
    c("cancel: the task's state says cancelled",
      (read_json(os.path.join(stopped, "state", "task0.json")) or {}).get("state")
      == "cancelled")
    phase("cancel")


SURVEY_MAPS = ["broken.exr", "clear.exr", "sky/overcast.exr"]


def survey_lines(out):
    """survey.jsonl without the seconds each task took."""
    with open(os.path.join(out, "survey.jsonl")) as f:
        lines = [json.loads(line) for line in f]
    for line in lines:
        line.pop("seconds", None)
    return lines


def survey_checks(c, folder, cluster):
    """`sunlit farm analyze` (the HDRI library survey) on three maps: one
    array element per map and the gather after them."""
    sys.path.insert(0, os.path.join(ROOT, "tests", "py"))
    import survey_maps
    from sunlit import native
    farm = Farm(cluster)
    library, out = os.path.join(folder, "library"), os.path.join(folder, "survey")
    survey_maps.write_library(native, pathlib.Path(library), SURVEY_MAPS)
    status, output = farm.run("analyze", library, "--out", out, "--python", PYTHON, "--wait")
    c("survey: --wait exits 1 (a map failed) after queueing one element per map",
      status == 1 and "3 of 3 map(s) (0-2)" in output, status)
    c("survey: the broken map is named with the program's error",
      "broken.exr (sunlit analyze: %s" % os.path.join(library, "broken.exr") in output)
    record = read_json(os.path.join(out, "slurm.json")) or {}
    c("survey: slurm.json has the array and the gather job",
      bool(record.get("array") and record.get("after")),
      "array %s, gather %s" % (record.get("array"), record.get("after")))
    c("survey: Slurm's log of every element",
      all(os.path.exists(os.path.join(out, "logs", "slurm-%s_%d.out" % (record.get("array"), i)))
          for i in range(3)))
    lines = survey_lines(out)
    found = [(line["map"], line["status"]) for line in lines]
    c("survey: one line per map in index order",
      found == [("broken.exr", "failed"), ("clear.exr", "ok"), ("sky/overcast.exr", "ok")],
      found)
    c("survey: the clear sky is visible_sun, the overcast one has no source",
      lines[1]["analysis"]["verdict"] == "visible_sun"
      and "no_source" in lines[2]["analysis"]["warnings"])
    local = os.path.join(folder, "survey-local")
    status, _ = farm.run("analyze", library, "--out", local, "--local")
    c("survey: the same lines as the local runner's", status == 1
      and survey_lines(local) == lines)
    kept = os.stat(os.path.join(out, "maps", "sky_overcast.json")).st_mtime_ns
    os.unlink(os.path.join(out, "maps", "clear.png"))
    status, output = farm.run("analyze", library, "--out", out, "--python", PYTHON, "--wait")
    c("survey: a resubmission queues the failed map and the one whose overlay went missing",
      status == 1 and "2 of 3 map(s) (0-1)" in output and "1 already whole" in output, status)
    c("survey: the whole map's record is untouched, the survey the same",
      os.stat(os.path.join(out, "maps", "sky_overcast.json")).st_mtime_ns == kept
      and survey_lines(out) == lines)
    status, output = farm.run("cancel", out)
    c("survey: cancel knows it by its folder (nothing left in the queue)",
      status == 0 and "nothing in the queue" in output, status)


def main(checks):
    c = checks.check
    why = slurm_cluster.why_unavailable()
    if why:
        # Under CI the farm's Slurm side goes untested only when Slurm cannot
        # be had: its packages missing and Debian's archive, which
        # ./build.sh installs them from, out of reach.
        unreachable = slurm_cluster.archive_unreachable() if "missing" in why else ""
        if os.environ.get("CI") and not unreachable:
            c("a Slurm cluster can be started here (CI)", False,
              why + ("" if "missing" not in why else "; yet Debian's archive is reachable"))
        else:
            if unreachable:
                why += "; Debian's archive unreachable: " + unreachable
            print("\n!!\n!! farm Slurm test SKIPPED: %s\n!!\n" % why)
            blender_probe.skipped("the farm on Slurm", why)
            c("skipped loudly: %s" % why, True)
        return
    addon_utils.enable("sunlit", default_set=False)
    folder = os.path.realpath(tempfile.mkdtemp(prefix="sunlit-farm-slurm-"))
    os.chmod(folder, 0o755)
    start = time.monotonic()
    try:
        with slurm_cluster.Cluster() as cluster:
            c("the cluster started", True, "%.1f s" % (time.monotonic() - start))
            try:
                cluster_checks(c, folder, cluster)
                # The survey runs `sunlit analyze` and Debian's Python, no
                # Blender: one lane makes it (tests/blender/run.py).
                if blender_probe.lane_independent_checks():
                    survey_start = time.monotonic()
                    survey_checks(c, folder, cluster)
                    print("phase %-34s %6.1f s" % ("the survey",
                                                   time.monotonic() - survey_start))
                else:
                    print("the survey: made in the lane-independent lane only")
            finally:
                print(cluster.logs(tail=15))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    seconds = time.monotonic() - start
    # Its time is reported, not asserted: speed is measured in bench/blender/farm_slurm.py.
    print("farm on Slurm: the cluster part took %.1f s" % seconds)


if __name__ == "__main__":
    blender_probe.run(main, "farm on Slurm")
