"""The farm's Slurm side without a cluster (addon/sunlit/farm: slurm,
submit, worker, summary, state): fake sbatch, squeue, scancel and
scontrol on PATH record what they are asked and answer as Slurm does; a
fake `blender` answers the .blend check (how `sunlit farm`, the C CLI,
hands over to python3 -m sunlit.farm is test_cli_farm_handover.py's). Checks the sbatch command lines
(one array of the tasks not yet whole, the job after it with afterany,
CPUs only, the partition only when given), the scripts, slurm.json, the
refusal of a folder with a job in the queue or planned otherwise, the
check's problems reported together with DIR untouched, the task runner's
states, retries (scontrol requeue while SLURM_RESTART_COUNT < K) and
fault injection, and the summary's reasons."""

import json
import os
import stat
import subprocess
import sys
import textwrap

import numpy as np
import pytest

ADDON = os.path.join(os.path.dirname(__file__), "..", "..", "addon")
sys.path.insert(0, ADDON)
from sunlit.farm import merge, plan, slurm, state, submit, summary, worker  # noqa: E402

# The farm's Python, through fake Slurm commands and a fake Blender; the C
# CLI's hand-over is test_cli_farm_handover.py's (conftest.py).
pytestmark = pytest.mark.python_side

FAKE_SLURM = textwrap.dedent('''\
    #!{python}
    """A fake Slurm command: logs its argv and stdin, answers from files."""
    import json, os, sys
    folder = os.environ["FAKE_SLURM"]
    name = os.path.basename(sys.argv[0])
    stdin = sys.stdin.read() if name == "sbatch" else ""
    with open(os.path.join(folder, "calls.jsonl"), "a") as f:
        f.write(json.dumps({{"name": name, "argv": sys.argv[1:], "stdin": stdin}}) + "\\n")
    if name == "sbatch":
        counter = os.path.join(folder, "next-id")
        job = int(open(counter).read()) if os.path.exists(counter) else 100
        open(counter, "w").write(str(job + 1))
        print(job)
    elif name == "squeue":
        listing = os.path.join(folder, "squeue.txt")
        if os.path.exists(listing):
            sys.stdout.write(open(listing).read())
    ''')

FAKE_BLENDER = textwrap.dedent('''\
    #!{python}
    """A fake Blender: answers sunlit.farm.check with FAKE_CHECK, and runs
    a task as FAKE_TASK says (exit status and the lines it prints)."""
    import json, os, sys
    code = " ".join(sys.argv[i + 1] for i, a in enumerate(sys.argv) if a == "--python-expr")
    if "sunlit.farm.check" in code:
        print("SUNLIT_FARM_CHECK " + os.environ["FAKE_CHECK"])
        sys.exit(0)
    task = json.loads(os.environ.get("FAKE_TASK", '{{"status": 0, "lines": []}}'))
    for line in task["lines"]:
        print(line)
    sys.exit(task["status"])
    ''')

FACTS = {"width": 8, "height": 4, "frame_current": 1, "frame_start": 1, "frame_end": 3,
         "noise_threshold": 0.0, "time_limit_s": 0.0}


def executable(path, text):
    with open(path, "w") as f:
        f.write(text)
    os.chmod(path, os.stat(path).st_mode | stat.S_IXUSR)


@pytest.fixture
def fake(tmp_path, monkeypatch):
    bin_folder = tmp_path / "bin"
    bin_folder.mkdir()
    for name in ("sbatch", "squeue", "scancel", "scontrol"):
        executable(bin_folder / name, FAKE_SLURM.format(python=sys.executable))
    executable(bin_folder / "blender", FAKE_BLENDER.format(python=sys.executable))
    monkeypatch.setenv("PATH", "%s:%s" % (bin_folder, os.environ["PATH"]))
    monkeypatch.setenv("FAKE_SLURM", str(tmp_path))
    monkeypatch.setenv("FAKE_CHECK", json.dumps({"facts": FACTS, "problems": [],
                                                 "analysis": None}))
    for name in ("SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_JOB_ID", "SLURM_JOB_ID",
                 "SLURM_RESTART_COUNT", "SLURM_CPUS_PER_TASK", worker.FAULTS_VARIABLE):
        monkeypatch.delenv(name, raising=False)
    blend = tmp_path / "scene.blend"
    blend.write_bytes(b"BLENDER-fake")

    class Fake:
        folder = tmp_path
        blender = str(bin_folder / "blender")
        scene = str(blend)

        def calls(self, name=None):
            path = tmp_path / "calls.jsonl"
            if not path.exists():
                return []
            found = [json.loads(line) for line in path.read_text().splitlines()]
            return [c for c in found if name is None or c["name"] == name]

        def squeue(self, text):
            (tmp_path / "squeue.txt").write_text(text)

    return Fake()


def write_exr(path, width, height, value=0.5):
    oiio = pytest.importorskip("OpenImageIO")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    pixels = np.full((height, width, 4), value, np.float32)
    out = oiio.ImageOutput.create(path)
    assert out.open(path, oiio.ImageSpec(width, height, 4, "float"))
    assert out.write_image(pixels)
    out.close()


def submit_args(fake, out, *more):
    return submit.submit_parser().parse_args(
        [fake.scene, "--out", str(out), "--blender", fake.blender, "--python", "python3"]
        + list(more))


def option(argv, name):
    found = [a.split("=", 1)[1] for a in argv if a.startswith(name + "=")]
    return found[0] if found else None


# ---- slurm.py ----

def test_index_ranges():
    assert slurm.index_ranges([0, 1, 2, 5, 7, 8]) == "0-2,5,7-8"
    assert slurm.index_ranges([3]) == "3"
    assert slurm.index_ranges([4, 2, 3, 3]) == "2-4"
    with pytest.raises(ValueError):
        slurm.index_ranges([])


def test_script_quotes_and_passes_the_index():
    text = slurm.script(["python3", "-m", "sunlit.farm", "task", "/a b/c's", slurm.ARRAY_INDEX],
                        {"PYTHONPATH": "/x y"}, "a comment")
    lines = text.splitlines()
    assert lines[0] == "#!/bin/sh" and lines[1] == "# a comment"
    assert "export PYTHONPATH='/x y'" in lines
    assert lines[-1] == ("exec python3 -m sunlit.farm task '/a b/c'\"'\"'s' "
                         "\"${SLURM_ARRAY_TASK_ID}\"")
    # The shell reads it back as the same words.
    words = subprocess.run(["sh", "-c", lines[-1].replace("exec python3", "printf '%s\\n'"),
                            ], env={"SLURM_ARRAY_TASK_ID": "7"}, capture_output=True,
                           text=True).stdout.splitlines()
    assert words == ["-m", "sunlit.farm", "task", "/a b/c's", "7"]


def test_submit_array_command_lines(fake, tmp_path):
    record = slurm.submit_array("job", ["run", slurm.ARRAY_INDEX], [0, 1, 2, 5],
                                str(tmp_path / "logs"), after=["finish"],
                                options=slurm.resources("gpu", 2, None), chdir="/d")
    array, after = fake.calls("sbatch")
    assert record["array"] == "100" and record["after"] == "101"
    assert record["array_spec"] == "0-2,5" and record["indices"] == [0, 1, 2, 5]
    assert option(array["argv"], "--array") == "0-2,5"
    assert option(array["argv"], "--partition") == "gpu"
    assert option(array["argv"], "--cpus-per-task") == "2"
    assert not any(a.startswith("--mem") for a in array["argv"])
    assert "--requeue" in array["argv"] and "--parsable" in array["argv"]
    assert option(array["argv"], "--open-mode") == "append"
    assert option(array["argv"], "--output").endswith("logs/slurm-%A_%a.out")
    assert option(array["argv"], "--chdir") == "/d"
    assert array["stdin"].splitlines()[-1] == 'exec run "${SLURM_ARRAY_TASK_ID}"'
    assert option(after["argv"], "--dependency") == "afterany:100"
    assert option(after["argv"], "--partition") == "gpu"
    assert option(after["argv"], "--cpus-per-task") is None
    assert after["stdin"].splitlines()[-1] == "exec finish"


def test_resources_ask_for_cpus_only_and_the_default_partition():
    assert slurm.resources() == []
    assert slurm.resources(cpus_per_task=4) == ["--cpus-per-task=4"]
    assert slurm.resources(mem="8G") == ["--mem=8G"]


def test_no_array_when_every_task_is_whole(fake, tmp_path):
    record = slurm.submit_array("job", ["run"], [], str(tmp_path / "logs"), after=["finish"])
    (only,) = fake.calls("sbatch")
    assert record["array"] is None and record["after"] == "100"
    assert option(only["argv"], "--dependency") is None


def test_queue_reads_squeue_without_accounting(fake):
    fake.squeue("7_0|7|RUNNING|None\n7_1|7|PENDING|Resources\n7_2|7|COMPLETED|None\n"
                "8|8|PENDING|Dependency\n9|9|RUNNING|None\n")
    listing = slurm.queue(["7", "8"])
    assert listing == {"7": [("7_0", "RUNNING", "None"), ("7_1", "PENDING", "Resources")],
                       "8": [("8", "PENDING", "Dependency")]}
    (call,) = fake.calls("squeue")
    assert "--me" in call["argv"] and "--array" in call["argv"]
    fake.squeue("7_2|7|COMPLETED|None\n")
    assert slurm.queue(["7"]) == {} and not slurm.active(["7", "8"])


def test_slurm_errors_name_the_command(fake, tmp_path, monkeypatch):
    executable(tmp_path / "bin" / "sbatch", "#!/bin/sh\necho 'sbatch: error: no partition' >&2\n"
               "exit 1\n")
    with pytest.raises(slurm.SlurmError, match="no partition"):
        slurm.sbatch("#!/bin/sh\n", [])
    monkeypatch.setenv("PATH", "/nonexistent")
    with pytest.raises(slurm.SlurmError, match="not found on PATH"):
        slurm.run(["squeue"])


# ---- submit ----

def test_submit_writes_the_job_and_queues_every_task(fake, tmp_path):
    out = tmp_path / "job"
    assert submit.submit(submit_args(fake, out, "--frames", "1-3", "--tiles", "2",
                                     "--partition", "render", "--retries", "3")) == 0
    job = plan.read(str(out))
    assert job["tiles"] == 2 and job["frames"] == [1, 3] and len(plan.tasks(job)) == 6
    record = json.load(open(out / "slurm.json"))
    assert record["array"] == "100" and record["after"] == "101"
    assert record["array_spec"] == "0-5"
    assert record["task_command"] == ["python3", "-m", "sunlit.farm", "task", str(out),
                                      slurm.ARRAY_INDEX, "--blender", fake.blender,
                                      "--retries", "3"]
    assert record["after_command"] == ["python3", "-m", "sunlit.farm", "finish", str(out)]
    array, after = fake.calls("sbatch")
    assert option(array["argv"], "--partition") == "render"
    assert "export PYTHONPATH=" in array["stdin"]
    assert option(after["argv"], "--dependency") == "afterany:100"
    assert all(state.read(str(out), i)["state"] == "queued" for i in range(6))


def test_submit_without_partition_uses_the_default(fake, tmp_path):
    assert submit.submit(submit_args(fake, tmp_path / "job")) == 0
    for call in fake.calls("sbatch"):
        assert option(call["argv"], "--partition") is None
        assert not any(a.startswith("--mem") for a in call["argv"])


def test_resubmission_queues_only_what_is_not_whole(fake, tmp_path):
    out = tmp_path / "job"
    assert submit.submit(submit_args(fake, out, "--frames", "1-3")) == 0
    job = plan.read(str(out))
    items = plan.tasks(job)
    write_exr(items[0]["output"], 8, 4)
    write_exr(items[2]["output"], 8, 4)
    write_exr(items[1]["output"], 5, 4)  # the wrong size: not whole
    fake.squeue("")
    assert submit.submit(submit_args(fake, out, "--frames", "1-3")) == 0
    record = json.load(open(out / "slurm.json"))
    assert record["array_spec"] == "1"
    assert record["previous"][0]["array"] == "100"
    write_exr(items[1]["output"], 8, 4)
    assert submit.submit(submit_args(fake, out, "--frames", "1-3")) == 0
    record = json.load(open(out / "slurm.json"))
    assert record["array"] is None and record["after"]  # the summary job only


def test_submit_refuses_a_folder_with_a_job_in_the_queue(fake, tmp_path, capsys):
    out = tmp_path / "job"
    assert submit.submit(submit_args(fake, out)) == 0
    fake.squeue("100_0|100|RUNNING|None\n")
    assert submit.submit(submit_args(fake, out)) == 1
    assert "has a job in the queue" in capsys.readouterr().err
    assert len(fake.calls("sbatch")) == 2  # the first submission's only


def test_submit_refuses_a_folder_planned_otherwise(fake, tmp_path, capsys):
    out = tmp_path / "job"
    assert submit.submit(submit_args(fake, out, "--tiles", "2")) == 0
    assert submit.submit(submit_args(fake, out, "--tiles", "4")) == 2
    assert "holds another job (its tiles differs)" in capsys.readouterr().err


def test_problems_are_reported_together_and_nothing_is_written(fake, tmp_path, monkeypatch,
                                                              capsys):
    monkeypatch.setenv("FAKE_CHECK", json.dumps({"facts": FACTS, "problems": [
        "scene 'Scene' has no camera", "the HDRI of world 'W' is not found at /x.exr"],
        "analysis": None}))
    out = tmp_path / "job"
    # 11 tiles across an 8 x 4 image: a planning problem on top of the two.
    assert submit.submit(submit_args(fake, out, "--tiles", "11")) == 2
    err = capsys.readouterr().err
    assert "no camera" in err and "/x.exr" in err and "11 tiles across 8 pixels" in err
    assert not out.exists() and fake.calls("sbatch") == []


def test_tiles_refused_with_a_noise_threshold(fake, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("FAKE_CHECK", json.dumps({"facts": dict(FACTS, noise_threshold=0.01),
                                                 "problems": [], "analysis": None}))
    assert submit.submit(submit_args(fake, tmp_path / "job", "--tiles", "2")) == 2
    assert "Noise Threshold" in capsys.readouterr().err


def test_a_missing_blend_is_a_usage_error(fake, tmp_path):
    args = submit_args(fake, tmp_path / "job")
    args.blend = str(tmp_path / "nothing.blend")
    assert submit.submit(args) == 2 and fake.calls() == []


def test_cancel_and_status(fake, tmp_path, capsys):
    out = tmp_path / "job"
    assert submit.submit(submit_args(fake, out, "--frames", "1-2")) == 0
    fake.squeue("100_0|100|RUNNING|None\n100_1|100|PENDING|Resources\n101|101|PENDING|"
                "Dependency\n")
    assert submit.status(str(out)) == 0
    text = capsys.readouterr().out
    assert "1 pending, 1 running" in text and "(in the queue)" in text
    assert submit.cancel_main([str(out)]) == 0
    (call,) = fake.calls("scancel")
    assert call["argv"] == ["100", "101"]
    fake.squeue("")
    state.write(str(out), 0, "cancelled", reason="task 0 (frame 1): cancelled (SIGTERM)")
    assert submit.status(str(out)) == 1
    text = capsys.readouterr().out
    assert "FAILED task 0 (frame 1): cancelled (SIGTERM)" in text
    assert json.load(open(out / "summary.json"))["complete"] is False


def test_plan_writes_the_job_for_another_manager(fake, tmp_path, capsys):
    out = tmp_path / "job"
    assert submit.plan_main([fake.scene, "--out", str(out), "--frames", "1-4", "--blender",
                             fake.blender, "--python", "python3"]) == 0
    text = capsys.readouterr().out
    assert "4 task(s), indices 0 to 3" in text
    assert "each task:   python3 -m sunlit.farm task %s INDEX --blender %s" % (
        out, fake.blender) in text
    assert "after them:  python3 -m sunlit.farm finish %s" % out in text
    assert "PYTHONPATH=" in text
    assert len(plan.tasks(plan.read(str(out)))) == 4 and fake.calls() == []


# ---- the task runner ----

def planned(fake, tmp_path, frames="1-3"):
    out = tmp_path / "job"
    assert submit.submit(submit_args(fake, out, "--frames", frames)) == 0
    return str(out)


def test_faults_parse():
    assert worker.faults(2, "1:fail:1,2:fail, 2:hold:3") == [("fail", None), ("hold", 3.0)]
    assert worker.faults(0, "") == []
    with pytest.raises(ValueError):
        worker.faults(0, "0:explode")


def test_a_task_that_succeeds_is_done(fake, tmp_path, monkeypatch):
    folder = planned(fake, tmp_path)
    monkeypatch.setenv("FAKE_TASK", json.dumps({"status": 0, "lines": [
        "sunlit.farm: task 1 (frame 2) rendered in 1.00 s -> x"]}))
    assert worker.main([folder, "1", "--blender", fake.blender]) == 0
    record = state.read(folder, 1)
    assert record["state"] == "done" and record["attempt"] == 1 and record["reason"] == ""
    monkeypatch.setenv("FAKE_TASK", json.dumps({"status": 0, "lines": [
        "sunlit.farm: task 1 (frame 2): x is whole, skipped"]}))
    assert worker.main([folder, "1", "--blender", fake.blender]) == 0
    assert state.read(folder, 1)["state"] == "skipped"


def test_the_index_comes_from_the_environment(fake, tmp_path, monkeypatch):
    folder = planned(fake, tmp_path)
    monkeypatch.setenv("SUNLIT_FARM_INDEX", "2")
    assert worker.main([folder, "--blender", fake.blender]) == 0
    assert state.read(folder, 2)["state"] == "done"
    assert worker.main([folder, "7", "--blender", fake.blender]) == 2


def test_a_failed_task_requeues_itself_under_slurm_until_the_limit(fake, tmp_path, monkeypatch):
    folder = planned(fake, tmp_path)
    monkeypatch.setenv("FAKE_TASK", json.dumps({"status": 1, "lines": [
        "sunlit.farm: task 0 (frame 1) failed: the BRDF file is gone"]}))
    monkeypatch.setenv("SLURM_ARRAY_TASK_ID", "0")
    monkeypatch.setenv("SLURM_ARRAY_JOB_ID", "100")
    monkeypatch.setenv("SLURM_JOB_ID", "105")
    monkeypatch.setenv("SLURM_RESTART_COUNT", "0")
    assert worker.main([folder, "--blender", fake.blender, "--retries", "1"]) == 1
    (call,) = fake.calls("scontrol")
    assert call["argv"] == ["requeue", "105"]
    record = state.read(folder, 0)
    assert record["state"] == "failed" and record.get("retrying") is True
    monkeypatch.setenv("SLURM_RESTART_COUNT", "1")  # the second attempt fails too
    assert worker.main([folder, "--blender", fake.blender, "--retries", "1"]) == 1
    assert len(fake.calls("scontrol")) == 1  # no more requeues
    record = state.read(folder, 0)
    assert record["state"] == "failed" and record["attempt"] == 2
    assert record["reason"] == "task 0 (frame 1) failed: the BRDF file is gone"
    assert not record.get("retrying")
    # Started more often than the limit (its node died each time): fails at once.
    monkeypatch.setenv("SLURM_RESTART_COUNT", "2")
    assert worker.main([folder, "--blender", fake.blender, "--retries", "1"]) == 1
    assert "more than its 1 retry allow" in state.read(folder, 0)["reason"]


def test_fault_injection_fails_the_first_attempts(fake, tmp_path, monkeypatch):
    folder = planned(fake, tmp_path)
    monkeypatch.setenv(worker.FAULTS_VARIABLE, "1:fail:1")
    assert worker.main([folder, "1", "--blender", fake.blender]) == 1
    assert "failing on purpose" in state.read(folder, 1)["reason"]
    monkeypatch.setenv("SLURM_ARRAY_TASK_ID", "1")
    monkeypatch.setenv("SLURM_RESTART_COUNT", "1")
    assert worker.main([folder, "--blender", fake.blender, "--retries", "1"]) == 0  # attempt 2
    log = open(state.log_of(folder, 1)).read()
    assert "attempt 1" in log and "attempt 2" in log


def test_a_task_stopped_by_sigterm_is_cancelled(fake, tmp_path):
    folder = planned(fake, tmp_path)
    env = dict(os.environ, PYTHONPATH=ADDON, **{worker.FAULTS_VARIABLE: "0:hold:30"})
    process = subprocess.Popen([sys.executable, "-m", "sunlit.farm", "task", folder, "0",
                                "--blender", fake.blender], env=env)
    for _ in range(100):
        if "holding" in (open(state.log_of(folder, 0)).read()
                         if os.path.exists(state.log_of(folder, 0)) else ""):
            break
        import time
        time.sleep(0.05)
    process.terminate()
    assert process.wait(timeout=20) == worker.CANCELLED_STATUS
    assert state.read(folder, 0)["state"] == "cancelled"
    assert state.last_word(folder, 0).endswith("cancelled (SIGTERM) on attempt 1")


# ---- summary ----

def test_summary_names_each_failure_and_why(fake, tmp_path):
    folder = planned(fake, tmp_path, frames="1-5")
    job = plan.read(folder)
    items = plan.tasks(job)
    write_exr(items[0]["output"], 8, 4)
    state.write(folder, 0, "done")
    state.write(folder, 1, "failed", attempt=2, reason="task 1 (frame 2) failed: boom")
    state.write(folder, 2, "running", attempt=1, host="node7")
    with open(state.log_of(folder, 2), "a") as f:
        f.write("sunlit.farm: task 2 (frame 3): 1 detection(s)\nsomething else\n")
    state.write(folder, 3, "done")  # but its output was deleted since
    report = summary.summarize(folder)
    assert report["tasks"] == 5 and report["done"] == 1 and not report["complete"]
    reasons = {f["index"]: f["reason"] for f in report["failed"]}
    assert reasons[1] == "task 1 (frame 2) failed: boom"
    assert reasons[2].startswith("stopped without a word on node7")
    assert "1 detection(s)" in reasons[2]
    assert "missing" in reasons[3]
    assert reasons[4].startswith("it never ran") or "queued" in reasons[4]
    assert [f["attempts"] for f in report["failed"]][:1] == [2]


def test_finish_merges_whole_frames_and_names_missing_tiles(fake, tmp_path):
    out = tmp_path / "job"
    assert submit.submit(submit_args(fake, out, "--tiles", "2")) == 0
    folder = str(out)
    job = plan.read(folder)
    items = plan.tasks(job)
    write_exr(items[0]["output"], 8, 4)
    assert summary.main([folder]) == 1
    report = json.load(open(out / "summary.json"))
    assert [f["index"] for f in report["failed"]] == [1]
    (merge_failed,) = report["merge_failed"]
    assert "scene_t1.exr: missing" in merge_failed["reason"]
    assert not os.path.exists(plan.merged_path(job, job["still_frame"]))
    write_exr(items[1]["output"], 8, 4, value=0.25)
    assert summary.main([folder]) == 0
    report = json.load(open(out / "summary.json"))
    assert report["complete"] and report["merged"] == [plan.merged_path(job, 1)]
    oiio = pytest.importorskip("OpenImageIO")
    merged = oiio.ImageInput.open(plan.merged_path(job, 1))
    spec = merged.spec()
    pixels = np.asarray(merged.read_image(0, 0, 0, spec.nchannels, "float"))
    merged.close()
    assert pixels.shape == (4, 8, 4)
    assert np.all(pixels[:, :4] == 0.5) and np.all(pixels[:, 4:] == 0.25)
