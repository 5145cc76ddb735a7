"""`sunlit analyze` and `sunlit extract` as a user runs them: many files at
once with failures among them, the JSON fields, the outputs of extract,
and bad input that must be named and leave no partial file."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

CLI = os.environ.get("SUNLIT_CLI") or os.path.join(
    os.path.dirname(__file__), "..", "..", "build", "sunlit")

SOURCE_FIELDS = {"direction", "elevation_deg", "azimuth_deg", "angular_radius_deg",
                 "pixels", "irradiance_rgb", "illuminance_normal", "illuminance_h",
                 "clipped"}
MAP_FIELDS = {"width", "height", "nits_per_unit", "dynamic_range",
              "dynamic_range_floored", "max_luminance", "sky_illuminance_h",
              "sun_sky_ratio", "warnings", "sources"}


def run(*args):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                          timeout=120)


@pytest.fixture
def sunny_map(tmp_path):
    """A 256 x 128 sky of 1 with a 2 x 2 pixel sun of 1e5 at elevation ~30."""
    rgb = np.ones((128, 256, 3), np.float32)
    rgb[42:44, 60:62] = 1e5
    path = tmp_path / "sunny.exr"
    native.Image.from_array(rgb).write_exr(path)
    return path


def test_analyze_json_has_the_documented_fields(sunny_map):
    result = run("analyze", "--json", sunny_map)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert MAP_FIELDS <= report.keys()
    assert report["width"] == 256 and report["height"] == 128
    assert report["nits_per_unit_source"] == "default"
    assert len(report["sources"]) == 1
    sun = report["sources"][0]
    assert SOURCE_FIELDS <= sun.keys()
    assert sun["elevation_deg"] == pytest.approx(90 - 43 / 128 * 180, abs=0.5)
    assert 0 <= sun["azimuth_deg"] < 360
    assert not sun["clipped"]


def test_nits_per_unit_scales_every_absolute_figure(sunny_map):
    plain = json.loads(run("analyze", "--json", sunny_map).stdout)
    scaled = json.loads(run("analyze", "--json", "--nits-per-unit", "179", sunny_map).stdout)
    assert scaled["nits_per_unit_source"] == "caller"
    assert "nits_assumed" not in scaled["warnings"]
    for key in ("max_luminance", "sky_illuminance_h"):
        assert scaled[key] == pytest.approx(179 * plain[key], rel=1e-9)
    assert scaled["sun_sky_ratio"] == pytest.approx(plain["sun_sky_ratio"], rel=1e-9)


def test_many_files_one_line_each_and_failures_do_not_stop_the_rest(sunny_map, tmp_path):
    empty = tmp_path / "empty.exr"
    empty.write_bytes(b"")
    text = tmp_path / "readme.hdr"
    text.write_text("not an image\n")
    truncated = tmp_path / "truncated.exr"
    truncated.write_bytes(sunny_map.read_bytes()[:400])
    missing = tmp_path / "missing.exr"
    files = [sunny_map, empty, text, truncated, missing, sunny_map]
    result = run("analyze", *files)
    assert result.returncode == 1
    rows = [line for line in result.stdout.splitlines()[1:] if line.strip()]
    assert len(rows) == 6  # one row per file, in order
    for row, path in zip(rows, files):
        assert row.startswith(path.name)
        assert ("error:" in row) == (path not in (sunny_map,))
    assert "the file is empty" in rows[1]
    for bad in (empty, text, truncated, missing):
        assert str(bad) in result.stderr
    assert "4 of 6 files failed" in result.stderr
    as_json = run("analyze", "--json", *files)
    lines = [json.loads(line) for line in as_json.stdout.splitlines()]
    assert len(lines) == 6
    assert [("error" in line) for line in lines] == [False, True, True, True, True, False]


def test_usage_errors_exit_2():
    assert run("analyze").returncode == 2
    assert run("analyze", "--radius-deg", "wide", "x.exr").returncode == 2
    assert run("analyze", "--bogus", "x.exr").returncode == 2
    assert run("nonsense").returncode == 2
    assert run("extract", "x.exr").returncode == 2
    assert run("analyze", "--help").returncode == 0


def test_extract_writes_residual_lights_and_overlay(sunny_map, tmp_path):
    residual, lights, overlay = (tmp_path / "r.exr", tmp_path / "l.json",
                                 tmp_path / "o.png")
    result = run("extract", sunny_map, "--residual", residual, "--lights", lights,
                 "--overlay", overlay)
    assert result.returncode == 0, result.stderr
    data = json.loads(lights.read_text())
    assert len(data["sources"]) == 1 and data["detection"]["fill"] == "surround"
    back = native.Image.load(residual).to_array()
    np.testing.assert_allclose(back, 1.0, atol=1e-4)  # the sun is gone, the sky whole
    assert overlay.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Energy: residual + light = original.
    original = native.Image.load(sunny_map)
    w = np.array([native.pixel_solid_angle(256, 128, r) for r in range(128)])
    e_residual = (back[..., 1] * w[:, None]).sum()
    e_original = (original.to_array()[..., 1] * w[:, None]).sum()
    assert e_residual + data["sources"][0]["irradiance_rgb"][1] == pytest.approx(
        e_original, rel=1e-5)


def test_extract_failure_leaves_no_partial_output(sunny_map, tmp_path):
    lights = tmp_path / "l.json"
    result = run("extract", sunny_map, "--residual", tmp_path / "no" / "r.exr",
                 "--lights", lights)
    assert result.returncode == 1
    assert "no/r.exr" in result.stderr
    assert not lights.exists()
    assert sorted(os.listdir(tmp_path)) == ["sunny.exr"]


def test_not_2_to_1_is_a_warning_and_tiny_maps_are_refused(tmp_path):
    wide = tmp_path / "wide.exr"
    native.Image.from_array(np.ones((50, 300, 3), np.float32)).write_exr(wide)
    report = json.loads(run("analyze", "--json", wide).stdout)
    assert "not_2_to_1" in report["warnings"]
    tiny = tmp_path / "tiny.exr"
    native.Image.from_array(np.ones((1, 1, 3), np.float32)).write_exr(tiny)
    result = run("analyze", tiny)
    assert result.returncode == 1
    assert str(tiny) in result.stderr and "too small" in result.stderr


def test_failing_file_and_large_ratio_keep_the_table_aligned(sunny_map, tmp_path):
    # A sun 1e8 x its sky: a sun:sky ratio of about 3e4, which "%7.3f"
    # printed as 9 characters, pushing the flags out of their column.
    rgb = np.full((128, 256, 3), 1e-3, np.float32)
    rgb[42:44, 60:62] = 1e5
    bright = tmp_path / "bright.exr"
    native.Image.from_array(rgb).write_exr(bright)
    empty = tmp_path / "empty.exr"
    empty.write_bytes(b"")
    # Both streams into one, as in a terminal or `2>&1 | less`.
    result = subprocess.run([CLI, "analyze", str(sunny_map), str(empty), str(bright)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            timeout=120)
    lines = result.stdout.splitlines()
    header = lines[0]
    assert header.startswith("file")
    flags_at = header.index("flags")
    rows = [line for line in lines[1:] if not line.startswith("sunlit analyze")]
    assert [row.split()[0] for row in rows] == ["sunny.exr", "empty.exr", "bright.exr"]
    error_row = rows[1]
    assert "error: the file is empty" in error_row
    for row in (rows[0], rows[2]):
        assert row[flags_at - 1] == " " and row[flags_at] != " ", row
        assert "nits_assumed" in row[flags_at:].split()[0].split(",")
    # The ratio is the last figure before the nits/u column (the kind
    # column stands between nits/u and the flags).
    ratio = float(rows[2][:header.index("nits/u")].split()[-1])
    assert ratio > 1e4


def _table(*paths):
    """The analyze table of `paths`: the header, then one row per file (the
    messages on stderr kept apart)."""
    result = run("analyze", *paths)
    lines = result.stdout.splitlines()
    return lines[0], lines[1:]


def test_long_names_sharing_a_prefix_stay_apart_and_aligned(sunny_map, tmp_path):
    # Cut to 28 characters, these two names printed the same.
    prefix = "panorama_2025-06-21_garden_bay"
    assert len(prefix) == 30
    first = tmp_path / (prefix + "_bracket_0001.exr")
    second = tmp_path / (prefix + "_bracket_0002.exr")
    first.write_bytes(sunny_map.read_bytes())
    second.write_bytes(sunny_map.read_bytes())
    empty = tmp_path / (prefix + "_bracket_0003_empty.exr")
    empty.write_bytes(b"")
    header, rows = _table(sunny_map, first, empty, second)
    assert [row.split()[0] for row in rows] == [
        "sunny.exr", first.name, empty.name, second.name]
    size_at = header.index("size")
    flags_at = header.index("flags")
    # The name column is as wide as the longest name, the others follow it.
    assert header[:size_at].rstrip() == "file"
    assert size_at > len(empty.name)
    for row in (rows[0], rows[1], rows[3]):
        assert row[flags_at - 1] == " " and row[flags_at] != " ", row
        # The size is right-aligned under its header, as in a short table.
        assert row.split()[1] == "256x128"
        assert row.index("256x128") + len("256x128") == size_at + len("size"), row
    assert "error:" in rows[2]


def test_short_names_keep_the_28_character_column(sunny_map):
    header, rows = _table(sunny_map)
    assert header.index("size") - len("size") > 28 - 1
    assert header[:28].rstrip() == "file" and header[28] == " "


def test_flags_are_one_list_and_a_dash_only_when_empty(tmp_path):
    rgb = np.ones((128, 256, 3), np.float32)
    rgb[42:44, 60:62] = 1e5
    scaled = tmp_path / "scaled.exr"          # a scale from the file
    native.Image.from_array(rgb, nits_per_unit=1.0).write_exr(scaled)
    unscaled = tmp_path / "unscaled.exr"      # no scale: assumed
    native.Image.from_array(rgb).write_exr(unscaled)
    header, rows = _table(scaled, unscaled)
    flags_at = header.index("flags")
    flags = [row[flags_at:].split()[0] for row in rows]
    assert flags[0].startswith("implied_nits_per_unit=")
    assert flags[0].split(",") == [flags[0]]          # no "-" after it
    items = flags[1].split(",")
    assert items[0].startswith("implied_nits_per_unit=")
    assert "nits_assumed" in items and "-" not in items
    # The sun's own scale: nothing implied, no warning, so "-".
    result = run("analyze", scaled, "--calibrate-from-sun")
    header, rows = result.stdout.splitlines()[0], result.stdout.splitlines()[1:]
    assert rows[0][header.index("flags"):].split() == ["-"]


@pytest.mark.parametrize("command", ["analyze", "extract", "correct"])
def test_help_gives_the_radiance_default_scale(command):
    # A Radiance .hdr without EXPOSURE gets 179 (docs/files.md), not 1.
    text = " ".join(run(command, "--help").stdout.split())
    assert "179 / EXPOSURE" in text and "179 without an EXPOSURE line" in text


def test_analyze_overlay_is_extract_s_picture_of_the_same_detection(sunny_map, tmp_path):
    overlay = tmp_path / "analyze-overlay.png"
    result = run("analyze", "--json", "--overlay", overlay, sunny_map)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert len(report["sources"]) == 1
    extracted = tmp_path / "extract-overlay.png"
    assert run("extract", sunny_map, "--residual", tmp_path / "r.exr", "--lights",
               tmp_path / "l.json", "--overlay", extracted).returncode == 0
    assert overlay.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert overlay.read_bytes() == extracted.read_bytes()
    # The text table takes the option too.
    again = tmp_path / "text-overlay.png"
    assert run("analyze", "--overlay", again, sunny_map).returncode == 0
    assert again.read_bytes() == overlay.read_bytes()


def test_analyze_overlay_refusals_leave_no_picture(sunny_map, tmp_path):
    overlay = tmp_path / "o.png"
    # One picture for one map: two files are a usage error before any work.
    two = run("analyze", "--overlay", overlay, sunny_map, sunny_map)
    assert two.returncode == 2 and "--overlay draws one map; 2 files" in two.stderr
    assert run("analyze", sunny_map, "--overlay").returncode == 2
    # The input itself, and a folder that does not exist.
    assert run("analyze", "--overlay", sunny_map, sunny_map).returncode == 2
    missing = run("analyze", "--overlay", tmp_path / "no" / "o.png", sunny_map)
    assert missing.returncode == 1 and "no/o.png" in missing.stderr
    # A map that cannot be read: its error line, no picture.
    broken = tmp_path / "broken.exr"
    broken.write_bytes(sunny_map.read_bytes()[:400])
    failed = run("analyze", "--json", "--overlay", overlay, broken)
    assert failed.returncode == 1 and str(broken) in failed.stderr
    assert "error" in json.loads(failed.stdout)
    assert not overlay.exists()
    assert sorted(os.listdir(tmp_path)) == ["broken.exr", "sunny.exr"]
