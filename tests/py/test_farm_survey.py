"""The HDRI library survey (addon/sunlit/farm/survey.py) through its local
runner, with the C CLI of the build tree: a folder holding a clear sky
with its sun, an overcast sky, a clear sky clamped as a camera clamps its
sun, and a truncated file. Each map gets one line of survey.jsonl with the
analysis `sunlit analyze --json` gives for it on its own, the broken file
its line naming it and the program's own error; survey.md lists every map
with its overlay; a rerun skips whole outputs and redoes missing, cut or
outdated ones; two tasks at a time give the same survey."""

import json
import os
import subprocess
import sys

import pytest

ADDON = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "addon")
sys.path.insert(0, ADDON)
from sunlit import native  # noqa: E402
from sunlit.farm import survey  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import survey_maps  # noqa: E402

CLI = os.path.abspath(os.environ.get("SUNLIT_CLI") or os.path.join(
    os.path.dirname(__file__), "..", "..", "build", "sunlit"))
ELEVATION, AZIMUTH = survey_maps.ELEVATION, survey_maps.AZIMUTH
MAPS = ["broken.exr", "clear.exr", "clipped.exr", "sky/overcast.exr"]


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    """The folder of panoramas, with a preview picture and a hidden file
    that are no panoramas."""
    folder = tmp_path_factory.mktemp("library")
    survey_maps.write_library(native, folder, MAPS)
    # Picked by its name only: the survey leaves PNG files out unless asked.
    (folder / "preview.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (folder / ".hidden.exr").write_bytes(b"")
    return folder


def run_survey(folder, out, *extra):
    env = dict(os.environ, SUNLIT_CLI=CLI, PYTHONPATH=ADDON)
    return subprocess.run([sys.executable, "-m", "sunlit.farm", "analyze", str(folder),
                           "--out", str(out), "--local", *extra], capture_output=True,
                          text=True, env=env, timeout=600)


def farm(*args):
    env = dict(os.environ, SUNLIT_CLI=CLI, PYTHONPATH=ADDON)
    return subprocess.run([sys.executable, "-m", "sunlit.farm", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=600)


def jsonl(out):
    with open(out / "survey.jsonl") as f:
        return [json.loads(line) for line in f]


def by_map(lines):
    return {line["map"]: line for line in lines}


def the_sun(line):
    return next(s for s in line["analysis"]["sources"] if s["is_sun"])


@pytest.fixture(scope="module")
def surveyed(library, tmp_path_factory):
    out = tmp_path_factory.mktemp("survey")
    result = run_survey(library, out)
    return out, result


def test_plan_lists_the_panoramas_in_order_without_the_output_folder(library, tmp_path):
    # The output folder inside the library is left out, as are hidden files
    # and (without --ldr) PNG pictures.
    out = library / "survey-out"
    job = survey.plan(library, out, cli=CLI)
    try:
        assert [m["path"] for m in job["maps"]] == MAPS
        assert [m["index"] for m in job["maps"]] == [0, 1, 2, 3]
        assert [m["name"] for m in job["maps"]] == ["broken", "clear", "clipped",
                                                    "sky_overcast"]
        assert job["cli"] == CLI and survey.read_job(out) == job
        (out / "maps" / "inside.exr").write_bytes(b"")
        assert [m["path"] for m in survey.plan(library, out, cli=CLI)["maps"]] == MAPS
        with_ldr = survey.describe(library, out, CLI, ldr=True)
        assert [m["path"] for m in with_ldr["maps"]] == MAPS[:3] + ["preview.png", MAPS[3]]
        # Another set of analyze options is another survey.
        with pytest.raises(survey.SurveyError, match="other analyze options|analyze options"):
            survey.plan(library, out, ["--calibrate-from-sun"], cli=CLI)
    finally:
        subprocess.run(["rm", "-rf", str(out)], check=True)
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "notes.txt").write_text("no panorama\n")
    with pytest.raises(survey.SurveyError, match="no panoramas"):
        survey.plan(tmp_path / "empty", tmp_path / "out", cli=CLI)
    with pytest.raises(survey.SurveyError, match="is not a folder"):
        survey.plan(tmp_path / "nowhere", tmp_path / "out", cli=CLI)


def test_output_names_are_unique():
    # Folders joined by '_'; a shared name keeps the extension; a name still
    # shared (sub/c.exr and sub_c.exr) gets the map's index.
    assert survey.output_names(["a.exr", "a.hdr", "sub/c.exr", "sub_c.exr", "d.exr"]) == [
        "a_exr", "a_hdr", "sub_c_exr_2", "sub_c_exr_3", "d"]
    assert survey.output_names(["x/y/z.exr", "z.exr"]) == ["x_y_z", "z"]


def test_each_map_has_its_line_with_the_analysis_of_the_cli(library, surveyed):
    out, result = surveyed
    # A map failed, so the survey says so and exits 1, after doing the rest.
    assert result.returncode == 1, result.stderr
    assert "failed: broken.exr" in result.stderr
    lines = jsonl(out)
    assert [line["map"] for line in lines] == MAPS
    assert [line["index"] for line in lines] == [0, 1, 2, 3]
    assert [line["status"] for line in lines] == ["failed", "ok", "ok", "ok"]
    # The analysis of each map is what `sunlit analyze --json` gives for it
    # on its own, field for field.
    direct = subprocess.run([CLI, "analyze", "--json"] + [str(library / m) for m in MAPS],
                            capture_output=True, text=True, timeout=300)
    for line, expected in zip(lines[1:], direct.stdout.splitlines()[1:]):
        assert line["analysis"] == json.loads(expected)
    # The broken file: its line names it and carries the program's message.
    broken = lines[0]
    alone = subprocess.run([CLI, "analyze", "--json", str(library / "broken.exr")],
                           capture_output=True, text=True, timeout=120)
    assert broken["error"] == alone.stderr.strip()
    assert str(library / "broken.exr") in broken["error"]
    assert "Unexpected end of file" in broken["error"]
    assert "analysis" not in broken and "overlay" not in broken


def test_verdicts_of_clear_overcast_and_clipped_skies(surveyed):
    lines = by_map(jsonl(surveyed[0]))
    clear = lines["clear.exr"]
    sun = the_sun(clear)
    assert sun["elevation_deg"] == pytest.approx(ELEVATION, abs=0.5)
    assert sun["azimuth_deg"] == pytest.approx(AZIMUTH, abs=0.5)
    assert not sun["clipped"]
    # A model sky scaled to the IES levels: its sun is visible and its
    # sun:sky ratio is the IES clear-sky ratio it was scaled with.
    assert clear["analysis"]["verdict"] == "visible_sun"
    ies = native.daylight(sun["elevation_deg"])["ratio"]
    assert clear["ies_clear_sun_sky_ratio"] == pytest.approx(ies, rel=1e-12)
    assert clear["analysis"]["sun_sky_ratio"] == pytest.approx(ies, rel=0.02)
    overcast = lines["sky/overcast.exr"]["analysis"]
    assert overcast["sources"] == [] and "no_source" in overcast["warnings"]
    assert overcast["verdict"] == "low_range"
    assert lines["sky/overcast.exr"]["ies_clear_sun_sky_ratio"] is None
    clipped = lines["clipped.exr"]
    assert the_sun(clipped)["clipped"]
    assert {"clipped_source", "sun_underestimated"} <= set(clipped["analysis"]["warnings"])
    assert clipped["analysis"]["sun_sky_ratio"] < 0.1 * clipped["ies_clear_sun_sky_ratio"]


def test_markdown_lists_every_map_with_its_overlay(surveyed):
    out = surveyed[0]
    text = (out / "survey.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ") and
            not line.startswith("| #")]
    assert [row.split(" | ")[1] for row in rows] == MAPS
    assert "**failed**" in rows[0] and "broken.exr" in rows[0]
    assert "| visible_sun |" in rows[1] and "| yes |" in rows[1]
    assert "| clipped |" in rows[2] and "clipped_source" in rows[2]
    assert "| no |" in rows[3] and "no_source" in rows[3]
    for row, name in zip(rows[1:], ["clear", "clipped", "sky_overcast"]):
        assert '<img src="maps/%s.png"' % name in row
        assert survey.png_is_whole(out / "maps" / (name + ".png"))
    assert not (out / "maps" / "broken.png").exists()
    # Nothing half-written is left.
    leftovers = [name for _, _, files in os.walk(out) for name in files if ".part" in name]
    assert leftovers == []


def test_rerun_skips_whole_outputs_and_redoes_the_rest(library, surveyed, tmp_path):
    # A copy of the first survey: the folder is the job, wherever it is.
    out = tmp_path / "rerun"
    subprocess.run(["cp", "-a", str(surveyed[0]), str(out)], check=True)
    records = {m: os.stat(out / "maps" / (n + ".json")).st_mtime_ns
               for m, n in zip(MAPS, ["broken", "clear", "clipped", "sky_overcast"])}
    again = run_survey(library, out)
    assert again.returncode == 1
    for name in MAPS[1:]:
        assert "map %d %s is whole, skipped" % (MAPS.index(name), name) in again.stdout
    assert "broken.exr FAILED" in again.stdout    # a failure is tried again
    assert "3 ok, 1 failed (this run: 1 analysed, 3 skipped as whole" in again.stdout
    for name, base in zip(MAPS[1:], ["clear", "clipped", "sky_overcast"]):
        assert os.stat(out / "maps" / (base + ".json")).st_mtime_ns == records[name]
    # A missing overlay, a cut one and a map changed since: those three are
    # analysed again, and the survey equals the first one.
    (out / "maps" / "clear.png").unlink()
    with open(out / "maps" / "clipped.png", "r+b") as f:
        f.truncate(100)
    changed = library / "sky" / "overcast.exr"
    stamp = os.stat(changed)
    os.utime(changed, ns=(1, 1))
    try:
        third = run_survey(library, out)
    finally:
        os.utime(changed, ns=(stamp.st_atime_ns, stamp.st_mtime_ns))
    assert "(this run: 4 analysed, 0 skipped as whole" in third.stdout
    assert third.stdout.count("is whole, skipped") == 0
    first, now = jsonl(surveyed[0]), jsonl(out)
    for a, b in zip(first, now):
        for line in (a, b):
            line.pop("seconds"), line.pop("source_mtime_ns")
        assert a == b


def test_two_tasks_at_a_time_give_the_same_survey(library, surveyed, tmp_path):
    out = tmp_path / "parallel"
    result = run_survey(library, out, "--jobs", "2")
    assert result.returncode == 1
    first, now = jsonl(surveyed[0]), jsonl(out)
    for a, b in zip(first, now):
        for line in (a, b):
            line.pop("seconds")
        assert a == b
    assert len(now) == len(MAPS)


def test_gather_names_a_map_whose_task_left_nothing(library, surveyed, tmp_path):
    out = tmp_path / "gather"
    subprocess.run(["cp", "-a", str(surveyed[0]), str(out)], check=True)
    (out / "maps" / "clipped.json").unlink()
    gathered = farm("analyze-gather", out)
    assert gathered.returncode == 1 and "clipped.exr (no result" in gathered.stderr
    line = by_map(jsonl(out))["clipped.exr"]
    assert line["status"] == "missing" and "map 2 did not run" in line["error"]
    assert "**missing**" in (out / "survey.md").read_text()


def test_task_and_usage_refusals(library, surveyed, tmp_path):
    task = farm("analyze-task", surveyed[0], 7)
    assert task.returncode == 1 and "maps 0 to 3" in task.stderr
    assert farm("analyze-task", surveyed[0], "one").returncode == 2
    assert farm("analyze-task", tmp_path, 0).returncode == 1   # no survey there
    # A task on its own: a whole map is skipped, the broken one fails again.
    assert "is whole, skipped" in farm("analyze-task", surveyed[0], 1).stdout
    assert farm("analyze-task", surveyed[0], 0).returncode == 1
    # Options of the two paths are not mixed; no panoramas is no survey.
    assert farm("analyze", library, "--out", tmp_path / "o", "--local",
                "--partition", "p").returncode == 2
    assert farm("analyze", library, "--out", tmp_path / "o", "--jobs", "2").returncode == 2
    (tmp_path / "none").mkdir()
    empty = farm("analyze", tmp_path / "none", "--out", tmp_path / "o", "--local")
    assert empty.returncode == 2 and "no panoramas" in empty.stderr
