"""The sky module through the ctypes binding and the CLI.

Checks the CIE model against a numpy evaluation of its definition, the IES
levels against DESIGN.md's ratios, the rendered map's energy, and one
`sunlit sky` run whose EXR is read back with sunlit_image_load.
"""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

# CIE S 011/E:2003 table 1, (a, b, c, d, e) of types 1..15.
CIE_TABLE = [
    (4.0, -0.70, 0, -1.0, 0.00), (4.0, -0.70, 2, -1.5, 0.15),
    (1.1, -0.80, 0, -1.0, 0.00), (1.1, -0.80, 2, -1.5, 0.15),
    (0.0, -1.00, 0, -1.0, 0.00), (0.0, -1.00, 2, -1.5, 0.15),
    (0.0, -1.00, 5, -2.5, 0.30), (0.0, -1.00, 10, -3.0, 0.45),
    (-1.0, -0.55, 2, -1.5, 0.15), (-1.0, -0.55, 5, -2.5, 0.30),
    (-1.0, -0.55, 10, -3.0, 0.45), (-1.0, -0.32, 10, -3.0, 0.45),
    (-1.0, -0.32, 16, -3.0, 0.30), (-1.0, -0.15, 16, -3.0, 0.30),
    (-1.0, -0.15, 24, -2.8, 0.15),
]


def cie_reference(sky_type, zenith, azimuth, sun_zenith, sun_azimuth):
    """L / L_z from the standard's equations (radians; numpy arrays)."""
    a, b, c, d, e = CIE_TABLE[sky_type - 1]
    cos_chi = (np.cos(sun_zenith) * np.cos(zenith) + np.sin(sun_zenith)
               * np.sin(zenith) * np.cos(azimuth - sun_azimuth))
    chi = np.arccos(np.clip(cos_chi, -1, 1))

    def f(x):
        return 1 + c * (np.exp(d * x) - np.exp(d * np.pi / 2)) + e * np.cos(x) ** 2

    phi = 1 + a * np.exp(b / np.cos(zenith))
    return f(chi) * phi / (f(sun_zenith) * (1 + a * math.exp(b)))


def test_parameters_match_the_standard():
    assert native.cie_sky_type_count() == 15
    for sky_type, row in enumerate(CIE_TABLE, start=1):
        values, description = native.cie_sky_parameters(sky_type)
        assert values == pytest.approx(row, abs=0)
        assert description
    with pytest.raises(native.SunlitError) as error:
        native.cie_sky_parameters(0)
    assert error.value.status == "SUNLIT_ERROR_INVALID_ARGUMENT"


@pytest.mark.parametrize("sky_type", [1, 7, 12, 15])
def test_relative_luminance_matches_definition(sky_type):
    rng = np.random.default_rng(sky_type)
    sun_elevation, sun_azimuth = 25.0, 140.0
    for _ in range(200):
        zenith = rng.uniform(0, 0.999 * np.pi / 2)
        azimuth = rng.uniform(0, 2 * np.pi)
        direction = (np.sin(zenith) * np.sin(azimuth),
                     np.sin(zenith) * np.cos(azimuth), np.cos(zenith))
        got = native.cie_relative_luminance(sky_type, sun_elevation,
                                            sun_azimuth, direction)
        want = cie_reference(sky_type, zenith, azimuth,
                             np.radians(90 - sun_elevation),
                             np.radians(sun_azimuth))
        assert got == pytest.approx(want, rel=1e-9)
    assert native.cie_relative_luminance(sky_type, 25, 140, (0, 0, 1)) == \
        pytest.approx(1.0, abs=1e-14)


def test_integral_and_zenith_luminance():
    # The uniform sky (type 5): integral of cos(theta) over the hemisphere.
    assert native.cie_horizontal_integral(5, 30.0) == pytest.approx(np.pi, rel=1e-12)
    # Type 12 against a numpy midpoint rule on a 400 x 800 grid.
    nz = 400
    zenith = (np.arange(nz) + 0.5) * (np.pi / 2) / nz
    azimuth = (np.arange(2 * nz) + 0.5) * np.pi / nz
    zz, aa = np.meshgrid(zenith, azimuth, indexing="ij")
    values = cie_reference(12, zz, aa, np.radians(50), 0.0)
    brute = (values * np.cos(zz) * np.sin(zz)).sum() * (np.pi / 2 / nz) * (np.pi / nz)
    integral = native.cie_horizontal_integral(12, 40.0)
    assert brute == pytest.approx(integral, rel=2e-5)
    lz = native.cie_zenith_luminance(12, 40.0, 13000.0)
    assert lz * integral == pytest.approx(13000.0, rel=1e-13)


def test_ies_ratios():
    for elevation, ratio in [(10, 0.94), (20, 2.4), (30, 3.6), (40, 4.5),
                             (60, 5.7), (90, 6.3)]:
        levels = native.daylight(elevation)
        assert levels["ratio"] == pytest.approx(ratio, abs=0.1)
        assert levels["condition"] == "clear"
    assert native.air_mass(0.0) == pytest.approx(1.0, abs=5e-4)
    assert native.air_mass(90.0) == pytest.approx(37.92, abs=0.01)
    overcast = native.daylight(30.0, condition="overcast")
    assert overcast["e_direct_normal_lx"] == 0.0
    assert overcast["e_sky_horizontal_lx"] == pytest.approx(300 + 21000 * 0.5)
    with pytest.raises(ValueError):
        native.daylight(30.0, condition="foggy")


def test_render_energy():
    image, info = native.render_sky(width=512, cie_type=13, sun_elevation_deg=28.0,
                                    sun_azimuth_deg=200.0, supersampling=4)
    assert (image.width, image.height) == (512, 256)
    assert image.nits_per_unit == 1.0 and image.nits_source == "caller"
    sky_only, _ = native.render_sky(width=512, cie_type=13, sun_elevation_deg=28.0,
                                    sun_azimuth_deg=200.0, include_sun=False)
    levels = info["daylight"]
    assert sky_only.horizontal_illuminance() == pytest.approx(
        levels["e_sky_horizontal_lx"], rel=5e-3)
    # The sun's share, summed with exact pixel solid angles.
    diff = (image.to_array()[..., 1].astype(np.float64)
            - sky_only.to_array()[..., 1].astype(np.float64))
    solid = np.array([native.pixel_solid_angle(512, 256, row) for row in range(256)])
    sun_irradiance = (diff * solid[:, None]).sum()
    assert sun_irradiance == pytest.approx(levels["e_direct_normal_lx"], rel=1e-3)
    assert info["map_sun_irradiance_lx"] == pytest.approx(sun_irradiance, rel=1e-6)
    # The disc sits where the world azimuth says (no rotation).
    row, col = np.unravel_index(np.argmax(diff), diff.shape)
    direction = native.equirect_direction((col + 0.5) / 512, (row + 0.5) / 256)
    elevation = math.degrees(math.asin(direction[2]))
    azimuth = math.degrees(math.atan2(direction[0], direction[1])) % 360
    assert elevation == pytest.approx(28.0, abs=0.71)
    assert azimuth == pytest.approx(200.0, abs=0.71 / math.cos(math.radians(28)))
    with pytest.raises(TypeError):
        native.render_sky(colour="blue")
    with pytest.raises(native.SunlitError):
        native.render_sky(width=7)


def _cli():
    explicit = os.environ.get("SUNLIT_CLI")
    if explicit:
        return explicit
    return os.path.join(os.path.dirname(__file__), "..", "..", "build", "sunlit")


def test_cli_writes_an_exr_that_reads_back(tmp_path):
    out = tmp_path / "sky.exr"
    result = subprocess.run(
        [_cli(), "sky", "--type", "12", "--sun-elevation", "35", "--sun-azimuth", "150",
         "--width", "1024", "--sun", "--json", "-o", str(out)],
        capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["sun"]["drawn"] is True
    assert report["map"]["sun_irradiance_lx"] == pytest.approx(
        report["daylight"]["e_direct_normal_lx"], rel=1e-3)
    image = native.Image.load(out)
    assert (image.width, image.height) == (1024, 512)
    assert image.nits_source == "file"
    assert image.nits_per_unit == pytest.approx(1.0)
    assert image.horizontal_illuminance() == pytest.approx(
        report["map"]["horizontal_illuminance_lx"], rel=1e-5)
    # The sun's pixels stand for the sun on the horizontal plane: at 1024
    # wide (0.35 deg pixels) the map's E_h holds E_kh + E_dn sin h to 0.5%.
    assert image.horizontal_illuminance() == pytest.approx(
        report["daylight"]["e_global_horizontal_lx"], rel=5e-3)
    # A usage error: exit 2, nothing written.
    bad = subprocess.run([_cli(), "sky", "--type", "99", "--sun-elevation", "10",
                          "--sun-azimuth", "0", "-o", str(tmp_path / "bad.exr")],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2
    assert "99" in bad.stderr
    assert not (tmp_path / "bad.exr").exists()
