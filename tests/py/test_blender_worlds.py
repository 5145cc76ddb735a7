"""Blender's bundled studio-light worlds (blender-data, CC0): every one is
analysed without error, and what is known of them holds — sunrise and city
have clipped suns, forest an unclipped sun behind trees, sunset a sun on
the horizon, courtyard no visible sun."""

import json
import os
import subprocess

import pytest

WORLDS = "/usr/share/blender/datafiles/studiolights/world"
NAMES = ["city", "courtyard", "forest", "interior", "night", "studio", "sunrise", "sunset"]
CLI = os.environ.get("SUNLIT_CLI") or os.path.join(
    os.path.dirname(__file__), "..", "..", "build", "sunlit")

pytestmark = pytest.mark.skipif(not os.path.isdir(WORLDS),
                                reason="blender-data is not installed")


@pytest.fixture(scope="module")
def reports():
    paths = [os.path.join(WORLDS, name + ".exr") for name in NAMES]
    result = subprocess.run([CLI, "analyze", "--json", *paths], capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    return {os.path.basename(r["file"])[:-4]: r for r in lines}


def test_every_world_is_analysed(reports):
    assert sorted(reports) == NAMES
    for report in reports.values():
        assert report["width"] == 1024 and report["height"] == 512
        # DWAB compression leaves negative channels: counted, not fatal. Most
        # are clamped (the pixel's luminance stays >= 0); forest, studio and
        # sunset have no pixel of negative luminance at all.
        assert report["clamped_pixels"] > 0
        assert "clamped_channels" in report["warnings"]
        assert ("negative_pixels" in report["warnings"]) == (report["negative_pixels"] > 0)
        # No absolute scale in these files: no verdict without calibration.
        assert report["verdict"] == "needs_calibration"


@pytest.mark.parametrize("name", ["sunrise", "city"])
def test_clipped_suns_are_flagged(reports, name):
    sun = reports[name]["sources"][0]
    assert sun["clipped"]
    assert "clipped_source" in reports[name]["warnings"]


def test_forest_sun_is_found_and_not_clipped(reports):
    sun = reports["forest"]["sources"][0]
    assert not sun["clipped"]
    assert 10 < sun["elevation_deg"] < 30


def test_sunset_sun_is_on_the_horizon(reports):
    sun = reports["sunset"]["sources"][0]
    assert 0 <= sun["elevation_deg"] < 6


def test_courtyard_has_no_sun(reports):
    assert reports["courtyard"]["sources"] == []
    assert "no_source" in reports["courtyard"]["warnings"]


def test_outdoor_suns_share_the_maps_azimuth(reports):
    # The bundled outdoor maps are aligned with their sun at the same place
    # of the panorama (u ~ 0.6): one azimuth, whatever the elevation.
    azimuths = [reports[n]["sources"][0]["azimuth_deg"] for n in ("sunrise", "city", "forest",
                                                                  "sunset")]
    assert max(azimuths) - min(azimuths) < 1.0
