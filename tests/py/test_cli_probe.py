"""`sunlit probe`: the probe scene rendered under a panorama.

The map of most tests is a uniform dim sky (0.01) with a 2 x 2 pixel sun
of 2700 at 40 degrees elevation in the south, behind the camera (which
looks north), so the spheres' lit sides face it: the sun holds 99% of the
horizontal illuminance (ratio_before ~ 100). Checks:
- each mode writes its picture and its linear EXR, the picture being the
  EXR exposed so that the grey sphere's lit side is 0.18 and sRGB-encoded
  (IEC 61966-2-1, computed here);
- --compare writes one strip of 3 panels, labelled (the picture differs
  from the encoded EXR only in a band at the top left of each panel);
- energy: the grey sphere's mean with the sun extracted equals its mean
  without extraction within 3% (the extraction moves the sun's energy,
  it neither adds nor loses any);
- compensation to --ratio 400 scales the sun by s = 400 / ratio_before,
  and the lit side, 99% sunlight, brightens by s within 5%; the map, one
  small sun over a uniform grey sky, is not a daylight panorama to the
  classification (it reads as a studio: a lamp over an even surround), so
  these checks of the scaling pass --force;
- a broken panorama and conflicting outputs write nothing;
- a map of FLT_MAX pixels: the light terms past the renderer's float are
  counted (the same on 1 and 2 threads) and the text report warns.
"""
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
WIDTH = 96
FAST = ["--width", str(WIDTH), "--samples", "16", "--threads", "2"]


def run(*args, cwd=None):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                          timeout=300, cwd=cwd)


def snapshot(folder):
    return {name: (folder / name).read_bytes() for name in sorted(os.listdir(folder))
            if (folder / name).is_file()}


@pytest.fixture(scope="module")
def sunny(tmp_path_factory):
    folder = tmp_path_factory.mktemp("probe")
    rgb = np.full((128, 256, 3), 0.01, np.float32)
    # Row 35 is 40 deg up; column 192 (u = 0.75) looks along -Y: south.
    rgb[35:37, 192:194] = 2700.0
    native.Image.from_array(rgb).write_exr(folder / "sunny.exr")
    return folder


@pytest.fixture(scope="module")
def strip(sunny):
    result = run("probe", "sunny.exr", "-o", "strip.png", "--exr", "strip.exr",
                 "--compare", "--ratio", "400", "--force", "--json", *FAST, cwd=sunny)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout), sunny


def srgb_codes(linear):
    """IEC 61966-2-1 encoding to 8-bit codes, clipped to [0, 1]."""
    x = np.clip(linear, 0.0, 1.0)
    v = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return np.floor(v * 255 + 0.5)


def load_codes(path):
    """The 8-bit codes of a PNG: the library reads it decoded to linear."""
    linear = native.Image.load(path).to_array()
    return srgb_codes(linear)


@pytest.mark.parametrize("mode", ["off", "extract", "compensate"])
def test_each_mode_writes_its_picture_and_exr(sunny, mode):
    ratio = ["--ratio", "400", "--force"] if mode == "compensate" else []
    result = run("probe", "sunny.exr", "-o", mode + ".png", "--exr", mode + ".exr",
                 "--mode", mode, *ratio, "--json", *FAST, cwd=sunny)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    (panel,) = report["panels"]
    assert panel["mode"] == mode
    assert panel["lights"] == (0 if mode == "off" else 1)
    assert panel["samples_mean"] == 16 and panel["grey_pixels"] > 100
    # The CLI's pinhole model of the camera finds the grey sphere where the
    # renderer drew it: every pixel it expects there has the grey albedo and
    # the sphere's normal in the render's passes.
    assert panel["grey_pixels"] == panel["grey_pixels_expected"]
    assert 0 < panel["relative_error_mean"] < 1
    # An ordinary map: no light too bright for the renderer's float.
    assert panel["dropped_contributions"] == 0
    linear = native.Image.load(sunny / (mode + ".exr")).to_array()
    assert linear.shape == (WIDTH // 2, WIDTH, 3)
    assert report["exposure"] == pytest.approx(0.18 / panel["grey_lit_mean"], rel=1e-12)
    codes = load_codes(sunny / (mode + ".png"))
    expected = srgb_codes(report["exposure"] * linear)
    assert np.abs(codes - expected).max() <= 1  # rounding of the PNG round trip
    if mode == "compensate":
        assert panel["scale"] == pytest.approx(panel["correction"]["scale"], rel=1e-12)
        assert panel["scale"] == pytest.approx(
            400.0 / panel["correction"]["ratio_before"], rel=1e-9)


def test_the_sobol_sampler_renders_the_same_picture_twice_and_another_than_independent(sunny):
    images = {}
    for name, sampler in (("s1", "sobol"), ("s2", "sobol"), ("i", "independent")):
        result = run("probe", "sunny.exr", "-o", name + ".png", "--exr", name + ".exr",
                     "--sampler", sampler, *FAST, cwd=sunny)
        assert result.returncode == 0, result.stderr
        images[name] = native.Image.load(sunny / (name + ".exr")).to_array()
    np.testing.assert_array_equal(images["s1"], images["s2"])
    assert not np.array_equal(images["s1"], images["i"])
    # The same picture within noise (the median: the chrome sphere's
    # reflections of the sun are rare, bright samples).
    assert abs(np.median(images["s1"]) / np.median(images["i"]) - 1) < 0.05


def test_the_text_report_says_mode_sources_scale_samples_time_error(sunny):
    result = run("probe", "sunny.exr", "-o", "t.png", "--mode", "compensate", *FAST,
                 cwd=sunny)
    assert result.returncode == 0, result.stderr
    for words in ["compensate", "1 parallel light", "sources x", "samples/pixel",
                  " s, estimated error", "exposure x", "EV"]:
        assert words in result.stdout, (words, result.stdout)


def test_compare_writes_one_labelled_strip(strip):
    report, folder = strip
    assert [p["mode"] for p in report["panels"]] == ["off", "extract", "compensate"]
    assert (report["width"], report["height"]) == (3 * WIDTH, WIDTH // 2)
    linear = native.Image.load(folder / "strip.exr").to_array()
    assert linear.shape == (WIDTH // 2, 3 * WIDTH, 3)
    codes = load_codes(folder / "strip.png")
    assert codes.shape == linear.shape
    # One exposure, the original's, for all three.
    assert report["exposure"] == pytest.approx(
        0.18 / report["panels"][0]["grey_lit_mean"], rel=1e-12)
    differs = np.any(np.abs(codes - srgb_codes(report["exposure"] * linear)) > 1, axis=2)
    rows, columns = np.nonzero(differs)
    # The labels: in every panel, and nowhere but the top left band of one.
    for k in range(3):
        inside = (columns >= k * WIDTH) & (columns < (k + 1) * WIDTH)
        assert inside.sum() > 20, k
    assert rows.max() < 20
    # A label longer than its panel is set smaller: none runs into the next
    # panel (a margin of half the 10-pixel text height on each side).
    assert (columns % WIDTH).max() <= WIDTH - 3


def test_extraction_keeps_the_grey_spheres_energy(strip):
    report, _ = strip
    off, extract = report["panels"][0], report["panels"][1]
    assert off["lights"] == 0 and extract["lights"] == 1 and extract["sun_light"]
    assert extract["grey_mean"] == pytest.approx(off["grey_mean"], rel=0.03)


def test_compensation_brightens_the_lit_side_by_its_scale(strip):
    report, _ = strip
    extract, compensate = report["panels"][1], report["panels"][2]
    scale = compensate["scale"]
    assert scale == pytest.approx(4.0, rel=0.1)  # 400 / ~100
    # The lit side is ~99% sunlight: it brightens by the scale, less the sky's share.
    assert compensate["grey_lit_mean"] / extract["grey_lit_mean"] == pytest.approx(
        scale, rel=0.05)


@pytest.fixture(scope="module")
def weak_sky(tmp_path_factory):
    """A CIE clear sky for Tokyo, 2 April 2025 15:10, its sun divided by 8
    (as tests/py/test_correct.py makes it)."""
    folder = tmp_path_factory.mktemp("probe_sky")
    sun = native.sun_position("2025-04-02T15:10:00+09:00", 35.6762, 139.6503)
    image, _ = native.render_sky(width=256, cie_type=12,
                                 sun_elevation_deg=sun["elevation_deg"],
                                 sun_azimuth_deg=sun["azimuth_deg"], day_of_year=92)
    extraction = native.detect(image)
    full, residual = image.to_array(), extraction.residual()
    native.Image.from_array(residual + (full - residual) / 8.0,
                            nits_per_unit=1.0).write_exr(folder / "weak.exr")
    return folder


RECONSTRUCT = ["--lat", "35.6762", "--lon", "139.6503", "--time",
               "2025-04-02T15:10:00+09:00", "--sky-pixel", "auto"]


def test_reconstruct_mode_and_its_panel_in_compare(weak_sky):
    result = run("probe", "weak.exr", "-o", "r.png", "--mode", "reconstruct", "--json",
                 *RECONSTRUCT, *FAST, cwd=weak_sky)
    assert result.returncode == 0, result.stderr
    panel = json.loads(result.stdout)["panels"][0]
    assert panel["mode"] == "reconstruct"
    assert panel["scale"] == pytest.approx(8.0, rel=0.05)
    assert (weak_sky / "r.png").exists()
    result = run("probe", "weak.exr", "-o", "rc.png", "--compare", "--json", *RECONSTRUCT,
                 *FAST, cwd=weak_sky)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert [p["mode"] for p in report["panels"]] == ["off", "extract", "reconstruct"]
    # Without its options, reconstruct is a usage error that writes nothing.
    before = snapshot(weak_sky)
    result = run("probe", "weak.exr", "-o", "x.png", "--mode", "reconstruct", *FAST,
                 cwd=weak_sky)
    assert result.returncode == 2
    assert "needs --time" in result.stderr
    assert snapshot(weak_sky) == before


@pytest.mark.parametrize("content", [b"", b"not an image at all", "truncated"])
def test_a_broken_panorama_is_an_error_and_writes_nothing(sunny, tmp_path, content):
    if content == "truncated":
        content = (sunny / "sunny.exr").read_bytes()[:300]
    (tmp_path / "broken.exr").write_bytes(content)
    before = snapshot(tmp_path)
    for mode in ("off", "extract"):
        result = run("probe", "broken.exr", "-o", "out.png", "--exr", "out.exr",
                     "--mode", mode, *FAST, cwd=tmp_path)
        assert result.returncode == 1, (mode, result.stderr)
        assert "broken.exr" in result.stderr
        assert snapshot(tmp_path) == before


def test_a_missing_panorama_is_named(tmp_path):
    result = run("probe", "nowhere.exr", "-o", "out.png", *FAST, cwd=tmp_path)
    assert result.returncode == 1 and "nowhere.exr" in result.stderr
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("args, code, words", [
    (["-o", "out.png", "--exr", "sunny.exr"], 2, "--exr sunny.exr is the input"),
    (["-o", "sunny.png", "--exr", "./sunny.exr"], 2, "is the input"),
    (["-o", "nowhere/out.png"], 1, "nowhere"),
    (["-o", "out.exr"], 2, "-o names the sRGB picture"),
    (["-o", "out.png", "--exr", "out.hdr"], 2, ".exr"),
    (["-o", "out.png", "--compare", "--mode", "off"], 2, "--compare"),
    (["-o", "out.png", "--width", "8"], 2, "--width 8"),
    (["-o", "out.png", "--noise-threshold", "0"], 2, "--noise-threshold"),
    (["-o", "out.png", "--mode", "sideways"], 2, "--mode expects"),
    (["-o", "out.png", "--ratio", "-1"], 2, "--ratio"),
    (["--exr", "out.exr"], 2, "-o OUT.png is required"),
    (["-o", "out.png", "--width", "abc"], 2, "sunlit probe: --width expects a whole number"),
    (["-o", "out.png", "--seed", "1.5"], 2, "sunlit probe: --seed expects a whole number"),
    (["-o", "out.png", "--sampler", "halton"], 2,
     "sunlit probe: --sampler expects independent or sobol, got 'halton'"),
    (["-o", "a.png", "--exr", "a.exr", "--exr", "b.exr"], 2, "--exr is given twice"),
    (["-o", "a.png", "--output", "b.png"], 2, "-o is given twice"),
    (["-o", "out.png", "--mode", "off", "--ratio", "4"], 2,
     "--ratio is a correction option, and --mode off renders no correction"),
    (["-o", "out.png", "--day", "100"], 2, "--mode extract (the default) renders no"),
    (["-o", "out.png", "--mode", "extract", "--lat", "10"], 2, "--lat is a correction option"),
])
def test_conflicting_outputs_and_bad_options_are_refused(sunny, args, code, words):
    before = snapshot(sunny)
    result = run("probe", "sunny.exr", *args, *FAST, cwd=sunny)
    assert result.returncode == code, result.stderr
    assert words in result.stderr, result.stderr
    assert snapshot(sunny) == before
    if code == 2:
        # A usage error is its one line and where the usage is, never the
        # whole usage.
        lines = result.stderr.splitlines()
        assert len(lines) == 2 and lines[1] == "sunlit probe: see `sunlit probe --help`", \
            result.stderr


def test_a_missing_file_is_a_usage_error_of_two_lines(sunny):
    result = run("probe", "-o", "out.png", *FAST, cwd=sunny)
    assert result.returncode == 2
    assert result.stderr.splitlines() == ["sunlit probe: FILE is required",
                                          "sunlit probe: see `sunlit probe --help`"]


def test_a_link_to_the_input_is_refused(sunny, tmp_path):
    os.symlink(sunny / "sunny.exr", tmp_path / "link.exr")
    result = run("probe", sunny / "sunny.exr", "-o", tmp_path / "p.png", "--exr",
                 tmp_path / "link.exr", *FAST)
    assert result.returncode == 2 and "is the input" in result.stderr
    assert sorted(os.listdir(tmp_path)) == ["link.exr"]


STUDIO = "/usr/share/blender/datafiles/studiolights/world/studio.exr"


@pytest.mark.statistical
@pytest.mark.skipif(not os.path.exists(STUDIO), reason="Blender's studio.exr is not installed")
def test_the_lit_side_does_not_depend_on_the_renders_noise(tmp_path):
    # Blender's studio.exr: soft lights the map importance sampling finds
    # with noise, while the extraction samples them exactly. Both panels
    # light the sphere with the same light, so their lit-side figures must
    # agree within their statistics: the standard errors the probe reports
    # for them (from the variance pass; test_probe_scene checks them, and
    # the lit side's freedom from selection bias, on synthetic noise).
    # Picking the lit side by the pixels' noisy values read the noisier
    # panel ~9% brighter at 16 samples. 64 samples, 192 pixels wide (~1600
    # on the sphere): at 16, a pixel that drew one of the map's rare
    # bright samples can make a panel's own error several percent.
    result = run("probe", STUDIO, "-o", "s.png", "--compare", "--ratio", "4", "--json",
                 "--width", "192", "--samples", "64", "--threads", "2", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    off, extract = json.loads(result.stdout)["panels"][:2]
    assert extract["lights"] >= 1
    tolerance = 4.0 * np.hypot(off["grey_lit_mean_error"], extract["grey_lit_mean_error"])
    assert abs(off["grey_lit_mean"] - extract["grey_lit_mean"]) < tolerance, \
        (off["grey_lit_mean"], extract["grey_lit_mean"], tolerance)
    assert 0.0 < tolerance < 0.08 * extract["grey_lit_mean"]  # a test that can fail
    # And the figure is that of a clean render: the whole-sphere means,
    # which never depended on a selection, agree as closely.
    assert abs(off["grey_mean"] - extract["grey_mean"]) < 4.0 * np.hypot(
        off["grey_mean_error"], extract["grey_mean_error"])


def test_compare_on_a_map_without_a_sun_marks_the_correction_not_applicable(tmp_path):
    # A uniform sky: nothing to detect, so nothing to compensate.
    native.Image.from_array(np.full((64, 128, 3), 0.5, np.float32)).write_exr(
        tmp_path / "overcast.exr")
    result = run("probe", "overcast.exr", "-o", "c.png", "--exr", "c.exr", "--compare",
                 "--json", *FAST, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    panels = report["panels"]
    assert [p["mode"] for p in panels] == ["off", "extract", "compensate"]
    assert [p["applicable"] for p in panels] == [True, True, False]
    assert "no sun" in panels[2]["not_applicable"] and panels[2]["shows"] == "extract"
    assert "correction" not in panels[2] and panels[1]["lights"] == 0
    # The strip keeps three panels; the last repeats the extracted render.
    linear = native.Image.load(tmp_path / "c.exr").to_array()
    assert linear.shape == (WIDTH // 2, 3 * WIDTH, 3)
    assert np.array_equal(linear[:, 2 * WIDTH:], linear[:, WIDTH:2 * WIDTH])
    # The text report says so too.
    result = run("probe", "overcast.exr", "-o", "t.png", "--compare", *FAST, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "not applicable: no source was detected" in result.stdout
    # The correction alone asks for the impossible: an error that says why
    # and what works, and writes nothing.
    before = snapshot(tmp_path)
    for mode in ("compensate", "reconstruct"):
        result = run("probe", "overcast.exr", "-o", "x.png", "--mode", mode, *FAST,
                     *(RECONSTRUCT if mode == "reconstruct" else []), cwd=tmp_path)
        assert result.returncode == 1, result.stderr
        assert "no source was detected" in result.stderr
        assert "--mode " + mode + " needs a detected sun" in result.stderr
        assert snapshot(tmp_path) == before


def test_a_map_at_the_float_maximum_reports_the_light_left_out(tmp_path):
    # Every pixel FLT_MAX: the grey sphere's direct light from the map
    # (FLT_MAX x albedo x cos / pdf) passes float in some samples.
    rgb = np.full((32, 64, 3), np.finfo(np.float32).max, np.float32)
    native.Image.from_array(rgb).write_exr(tmp_path / "max.exr")
    counts = []
    for threads in (1, 2):
        result = run("probe", "max.exr", "-o", "max.png", "--mode", "off", "--json",
                     "--width", WIDTH, "--samples", 4, "--threads", threads, cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        (panel,) = json.loads(result.stdout)["panels"]
        counts.append(panel["dropped_contributions"])
    assert counts[0] > 0 and counts[0] == counts[1]
    result = run("probe", "max.exr", "-o", "max.png", "--mode", "off",
                 "--width", WIDTH, "--samples", 4, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert ("warning: %d light terms were too bright for the renderer's float" % counts[0]
            in result.stdout)
