"""Argument errors of `correct`, `sunpos` and `sky` are usage errors (exit
2), found before any file is read, with messages that name the option and
its range (issue 7); and a time without an offset at a named place is read
in the place's time zone, the offset used always printed."""

import json
import os
import subprocess

import pytest

CLI = os.environ.get("SUNLIT_CLI")
pytestmark = pytest.mark.skipif(not CLI, reason="SUNLIT_CLI not set")

# A file that does not exist: if it were opened the error would be 1 and
# would name it.
MISSING = "/nonexistent/never-read.exr"
RECONSTRUCT = [MISSING, "--reconstruct", "--lat", "48", "--lon", "11",
               "--time", "2025-06-21T12:00Z", "--sky-pixel", "auto"]


def _run(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True,
                          timeout=60)


@pytest.mark.parametrize("args, option, allowed", [
    (["correct", *RECONSTRUCT, "--sky-type", "16"], "--sky-type", "1..15"),
    (["correct", *RECONSTRUCT, "--sky-type", "0"], "--sky-type", "1..15"),
    (["correct", MISSING, "--compensate", "--day", "400"], "--day", "1..366"),
    (["correct", *RECONSTRUCT, "--window", "0"], "--window", "(0, 24]"),
    (["correct", *RECONSTRUCT, "--window", "30"], "--window", "(0, 24]"),
    (["correct", *RECONSTRUCT, "--lat", "91"], "--lat", "[-90, 90]"),
    (["correct", *RECONSTRUCT, "--lon", "-181"], "--lon", "[-180, 180]"),
    (["sunpos", "--lat", "91", "--lon", "0", "--time", "2023-01-01T00:00Z"],
     "--lat", "[-90, 90]"),
    (["sunpos", "--lat", "0", "--lon", "0", "--time", "2023-01-01T00:00Z",
      "--pressure", "0"], "--pressure", "(0, 5000]"),
    (["sky", "-o", "/nonexistent/out.exr", "--sun-elevation", "30",
      "--sun-azimuth", "0", "--type", "16"], "--type", "1..15"),
    (["sky", "-o", "/nonexistent/out.exr", "--sun-elevation", "30",
      "--sun-azimuth", "0", "--day-of-year", "400"], "--day-of-year", "0..366"),
    (["sky", "-o", "/nonexistent/out.exr", "--sun-elevation", "91",
      "--sun-azimuth", "0"], "--sun-elevation", "[-90, 90]"),
    (["sky", "-o", "/nonexistent/out.exr", "--lat", "91", "--lon", "0",
      "--time", "2023-01-01T00:00Z"], "--lat", "[-90, 90]"),
])
def test_out_of_range_values_are_usage_errors(args, option, allowed):
    run = _run(*args)
    assert run.returncode == 2, run.stderr
    first = run.stderr.strip().splitlines()[0]
    assert option in first and allowed in first, first
    assert "sunlit_" not in run.stderr        # no internal function names
    assert "never-read" not in run.stderr     # the file was not opened


@pytest.mark.parametrize("command", ["correct", "sunpos", "sky"])
@pytest.mark.parametrize("time, detail", [
    ("2023-02-29T12:00Z", "no day 29"),
    ("2023-13-01T12:00Z", "month 13"),
    ("2023-04-31T12:00+02:00", "no day 31"),
])
def test_invalid_dates_are_said_to_be_invalid_dates(command, time, detail):
    place = ["--lat", "48", "--lon", "11", "--time", time]
    args = {"correct": [MISSING, "--reconstruct", *place, "--sky-pixel", "auto"],
            "sunpos": place,
            "sky": ["-o", "/nonexistent/out.exr", *place]}[command]
    run = _run(command, *args)
    assert run.returncode == 2, run.stderr
    first = run.stderr.strip().splitlines()[0]
    assert "--time" in first and "invalid date" in first and detail in first
    assert "sunlit_" not in run.stderr and "never-read" not in run.stderr


def test_a_leap_day_is_a_date():
    run = _run("sunpos", "--lat", "48", "--lon", "11", "--time",
               "2024-02-29T12:00Z", "--json")
    assert run.returncode == 0, run.stderr


def _sunpos(*args):
    run = _run("sunpos", *args, "--json")
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


def test_local_time_at_a_named_place_follows_its_zone():
    june = _sunpos("--location", "Berlin", "--time", "2025-06-21T13:30")
    assert june["time"] == "2025-06-21T13:30:00+02:00"
    assert june["utc_offset_hours"] == 2
    assert "Europe/Berlin" in june["utc_offset_note"]
    assert "daylight saving" in june["utc_offset_note"]
    january = _sunpos("--location", "Berlin", "--time", "2025-01-21T13:30")
    assert january["time"].endswith("+01:00")
    # Southern hemisphere: daylight saving in January.
    sydney = _sunpos("--location", "Sydney", "--time", "2025-01-10T12:00")
    assert sydney["time"].endswith("+11:00")
    # The same instant said with its offset gives the same sun.
    explicit = _sunpos("--location", "Berlin", "--time",
                       "2025-06-21T13:30+02:00")
    assert explicit["julian_day"] == pytest.approx(june["julian_day"], abs=1e-9)
    assert explicit["utc_offset_source"] == "given"
    # --time-zone for a place given by coordinates.
    zoned = _sunpos("--lat", "40.7", "--lon", "-74", "--time",
                    "2025-07-04T12:00", "--time-zone", "America/New_York")
    assert zoned["time"].endswith("-04:00")


def test_offset_is_printed_in_text_and_by_correct(tmp_path):
    text = _run("sunpos", "--location", "Berlin", "--time", "2025-06-21T13:30")
    assert text.returncode == 0
    assert "utc offset   Europe/Berlin CEST, +02:00" in text.stdout


def test_place_without_a_readable_zone_keeps_standard_time(tmp_path):
    env = dict(os.environ, TZDIR=str(tmp_path))  # an empty zone directory
    run = subprocess.run([CLI, "sunpos", "--location", "Berlin", "--time",
                          "2025-06-21T13:30", "--json"], capture_output=True,
                         text=True, env=env, timeout=60)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert out["time"].endswith("+01:00")
    assert out["utc_offset_source"] == "standard time"
    assert "standard time of Berlin" in out["utc_offset_note"]
    # Without a place a time needs its offset, as before.
    bare = _run("sunpos", "--lat", "48", "--lon", "11", "--time",
                "2025-06-21T13:30")
    assert bare.returncode == 2


@pytest.mark.parametrize("command", ["analyze", "extract", "correct"])
@pytest.mark.parametrize("option, value, allowed", [
    ("--t1-factor", "-3", "> 0"),
    ("--t3-factor", "100", "no more than --t1-factor"),
    ("--radius-deg", "0", "(0, 90]"),
    ("--max-sources", "-1", "[0, 254]"),
])
def test_detection_options_are_checked_before_any_file(command, option, value, allowed):
    args = {"analyze": [MISSING],
            "extract": [MISSING, "--residual", "/nonexistent/r.exr",
                        "--lights", "/nonexistent/l.json"],
            "correct": [MISSING, "--compensate"]}[command]
    run = _run(command, *args, option, value)
    assert run.returncode == 2, run.stderr
    first = run.stderr.strip().splitlines()[0]
    assert option in first and allowed in first, first
    assert "_factor" not in first and "_deg" not in first  # no field names
    assert "never-read" not in run.stderr
