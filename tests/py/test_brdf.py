"""Tabular BRDFs through the Python binding and `sunlit brdf` as a user runs
it: bake, info (JSON fields, energy warnings), convert from a MERL file
written here, plot, and bad input."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

CLI = os.environ.get("SUNLIT_CLI") or os.path.join(
    os.path.dirname(__file__), "..", "..", "build", "sunlit")


def run(*args):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                          timeout=120)


def test_coordinates_round_trip():
    for sigma, theta, phi in [(0, 0, 0), (30, 30, 0), (60, 100, 250), (89, 5, 90)]:
        wi, wo = native.brdf_angles_to_directions(sigma, theta, phi)
        s, t, f = native.brdf_directions_to_angles(wi, wo)
        assert s == pytest.approx(sigma, abs=1e-9)
        assert t == pytest.approx(theta, abs=1e-9)
        if theta > 0:
            assert f == pytest.approx(phi, abs=1e-9)
    # phi = 0, theta = sigma: the view direction is the normal.
    _, wo = native.brdf_angles_to_directions(30, 30, 0)
    assert wo == pytest.approx([0, 0, 1], abs=1e-12)


def test_bake_lambert_and_values(tmp_path):
    with native.Brdf.bake("lambert", 8, albedo_rgb=(1, 1, 1)) as brdf:
        assert brdf.shape == (8, 8, 8)
        values = brdf.values()
        assert np.all(values == 1.0)
        assert brdf.evaluate([0.3, 0.1, 0.9], [-0.2, 0.5, 0.7]) == pytest.approx(1.0)
        assert brdf.albedo(45) == pytest.approx(1.0, abs=2e-4)
        # Monte Carlo white furnace through the sampler.
        rng = np.random.default_rng(3)
        wi = [math.sin(0.5), 0, math.cos(0.5)]
        estimates = []
        for u1, u2 in rng.random((4000, 2)):
            wo, pdf, value = brdf.sample(wi, u1, u2)
            assert pdf == pytest.approx(brdf.pdf(wi, wo), rel=1e-9)
            estimates.append(value[1] * max(wo[2], 0) / (math.pi * pdf))
        assert np.mean(estimates) == pytest.approx(1.0, abs=0.02)
        # set_values round trip, then DDR round trip.
        values[..., 0] = 0.5
        brdf.set_values(values)
        assert brdf.evaluate_angles(20, 10, 30)[0] == pytest.approx(0.5)
        path = tmp_path / "half.ddr"
        brdf.save_ddr(path)
    with native.Brdf.load_ddr(path) as back:
        assert np.allclose(back.values(), values, rtol=1e-8)


def test_load_errors_name_the_file(tmp_path):
    path = tmp_path / "broken.ddr"
    path.write_text("TypeColorModel RGB\nsigma 2\n 0 -5\n")
    with pytest.raises(native.SunlitError) as error:
        native.Brdf.load_ddr(path)
    assert error.value.status == "SUNLIT_ERROR_FORMAT"
    assert "broken.ddr" in str(error.value) and "line 3" in str(error.value)


def write_merl_lambert(path, albedo=1.0):
    """A MERL file of a Lambertian: f_r = albedo / pi everywhere."""
    n = 90 * 90 * 180
    scale = np.array([1.0, 1.15, 1.66]) / 1500.0
    with open(path, "wb") as handle:
        np.array([90, 90, 180], "<i4").tofile(handle)
        for c in range(3):
            np.full(n, albedo / math.pi / scale[c], "<f8").tofile(handle)


def test_cli_bake_info_convert_plot(tmp_path):
    out = tmp_path / "gold.ddr"
    result = run("brdf", "bake", "ggx-conductor", "--metal", "gold", "--roughness", "0.3",
                 "--resolution", "12", "-o", out, "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    assert len(info["sigma_deg"]) == 12 and len(info["albedo_rgb"]) == 12
    assert all(len(a) == 3 for a in info["albedo_rgb"])
    assert 0 <= info["reciprocity_error"] < 0.2
    # A coarse table of a rough metal overshoots only near grazing incidence,
    # where the lobe grows fastest (see docs/brdf.md); elsewhere albedo <= 1.
    for sigma, albedo in zip(info["sigma_deg"], info["albedo_rgb"]):
        if sigma < 80:
            assert max(albedo) <= 1.0
    assert len(info["warnings"]) == sum(
        max(a) > 1.001 for a in info["albedo_rgb"])

    result = run("brdf", "info", out, "--json")
    assert result.returncode == 0, result.stderr
    again = json.loads(result.stdout)
    assert np.allclose(again["albedo_rgb"], info["albedo_rgb"], rtol=1e-6)
    # Gold reflects red more than blue.
    assert again["albedo_rgb"][0][0] > again["albedo_rgb"][0][2]

    # An energy-violating table is reported.
    bright = tmp_path / "bright.ddr"
    assert run("brdf", "bake", "lambert", "--albedo", "1.5", "1.5", "1.5",
               "--resolution", "6", "-o", bright).returncode == 0
    result = run("brdf", "info", bright, "--json")
    assert result.returncode == 0
    assert len(json.loads(result.stdout)["warnings"]) == 6

    merl = tmp_path / "white.binary"
    write_merl_lambert(merl)
    converted = tmp_path / "white.ddr"
    result = run("brdf", "convert", merl, "-o", converted, "--resolution", "10")
    assert result.returncode == 0, result.stderr
    result = run("brdf", "info", converted, "--json")
    albedo = np.array(json.loads(result.stdout)["albedo_rgb"])
    assert albedo == pytest.approx(1.0, abs=2e-3)

    png = tmp_path / "gold.png"
    result = run("brdf", "plot", out, "-o", png)
    assert result.returncode == 0, result.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_bad_input(tmp_path):
    assert run("brdf").returncode == 2
    assert run("brdf", "bake", "plastic", "-o", tmp_path / "x.ddr").returncode == 2
    assert run("brdf", "bake", "lambert").returncode == 2
    assert run("brdf", "info", "--bogus", "x").returncode == 2
    help_text = run("brdf", "info", "--help")
    assert help_text.returncode == 0 and "usage" in help_text.stdout
    truncated = tmp_path / "short.binary"
    truncated.write_bytes(b"\x5a\x00\x00\x00" * 3 + b"\x00" * 100)
    result = run("brdf", "convert", truncated, "-o", tmp_path / "never.ddr")
    assert result.returncode == 1
    assert "short.binary" in result.stderr and "truncated" in result.stderr
    assert not (tmp_path / "never.ddr").exists()
    result = run("brdf", "info", tmp_path / "missing.ddr")
    assert result.returncode == 1 and "missing.ddr" in result.stderr
