"""What kind of panorama a map is, as `sunlit analyze` reports it and
`sunlit correct` follows it, on Blender's bundled worlds (blender-data,
CC0): studio, interior and night are not daylight and keep their sources as
measured unless --force is given; forest is daylight with a sun. The
default compensation target is the fitted sky's own sun:sky ratio; the
paper's fixed 4 far from it is warned about; a reconstruction at a wrong
time says where both suns were and what the fit moved."""

import json
import os
import re
import subprocess

import pytest

WORLDS = "/usr/share/blender/datafiles/studiolights/world"
CLI = os.environ.get("SUNLIT_CLI") or os.path.join(
    os.path.dirname(__file__), "..", "..", "build", "sunlit")

pytestmark = pytest.mark.skipif(not os.path.isdir(WORLDS),
                                reason="blender-data is not installed")

KINDS = {"studio": "studio", "interior": "interior", "night": "night",
         "forest": "daylight_sun"}
# Every figure of sunlit_scene_class, under its field's name.
SCENE_FIELDS = {"kind", "confidence", "evidence", "sun_index", "sun_elevation_deg",
                "sun_core_radius_deg", "sun_contrast", "sun_clipped", "sun_cct_k", "sun_duv",
                "sun_expected_cct_k", "second_source_share", "sources_near_horizon",
                "open_sky_fraction", "sky_cie_type", "sky_cie_rms_log_error", "sky_cct_k",
                "sky_daylight_distance", "upper_lower_ratio", "sky_luminance_nits",
                "calibrated", "sources_share"}
# Forest's sun, fitted at a guessed place and date (docs/correction.md,
# "Blender's sunrise and forest"): 09:14:30 and -14.06 deg put the model sun
# on the detected one.
FOREST_PLACE = ["--lat", "48", "--lon", "8"]
FOREST_TIME = "2024-09-20T09:14:30+02:00"
FOREST_AZIMUTH = "-14.06"
WRONG_TIME = "2024-09-20T15:00+02:00"


def world(name):
    return os.path.join(WORLDS, name + ".exr")


def run(*args, cwd=None):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                          timeout=300, cwd=cwd)


def correct_json(*args):
    result = run("correct", *args, "--json")
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def warning_names(report):
    return [w["name"] for w in report["warnings"]]


def warning(report, name):
    (found,) = [w for w in report["warnings"] if w["name"] == name]
    return found


@pytest.fixture(scope="module")
def analyses():
    result = run("analyze", "--json", *[world(name) for name in KINDS])
    assert result.returncode == 0, result.stderr
    reports = [json.loads(line) for line in result.stdout.splitlines()]
    return {os.path.basename(r["file"])[:-4]: r for r in reports}


@pytest.mark.parametrize("name", sorted(KINDS))
def test_analyze_reports_the_kind_of_each_world(analyses, name):
    report = analyses[name]
    assert report["scene_kind"] == KINDS[name]
    assert 0.5 <= report["scene_confidence"] <= 1.0
    scene = report["scene"]
    assert SCENE_FIELDS <= scene.keys()
    assert scene["kind"] == report["scene_kind"]
    assert scene["confidence"] == report["scene_confidence"]
    assert scene["evidence"] == report["scene_evidence"]
    assert report["scene_evidence"] and all(isinstance(e, str) for e in report["scene_evidence"])
    # The keys scripts read are all still there.
    assert {"verdict", "sun_sky_ratio", "sky_illuminance_h", "warnings", "sources"} <= report.keys()


def test_forest_rests_on_a_solar_disc_in_an_open_daylight_sky(analyses):
    scene = analyses["forest"]["scene"]
    assert "solar_disc" in scene["evidence"] and "no_solar_disc" not in scene["evidence"]
    assert scene["sun_index"] == 0
    assert scene["sun_elevation_deg"] == pytest.approx(
        analyses["forest"]["sources"][0]["elevation_deg"], abs=1e-9)
    assert 1 <= scene["sky_cie_type"] <= 15
    # Uncalibrated (no whiteLuminance in Blender's files).
    assert scene["calibrated"] is False


def test_the_text_table_has_a_kind_column_before_the_flags():
    result = run("analyze", world("interior"), world("forest"))
    assert result.returncode == 0, result.stderr
    header, *rows = result.stdout.splitlines()
    kind_at, flags_at = header.index("kind"), header.index("flags")
    assert header.index("nits/u") < kind_at < flags_at
    json_reports = [json.loads(line) for line in
                    run("analyze", "--json", world("interior"), world("forest")).stdout.splitlines()]
    for row, report in zip(rows, json_reports):
        kind, confidence = row[kind_at:flags_at].split()
        assert kind == report["scene_kind"]
        assert confidence == "%.2f" % report["scene_confidence"]
        # The flags stay last, in their column.
        assert row[flags_at - 1] == " " and row[flags_at] != " ", row


def test_an_interior_keeps_its_sources_as_measured(tmp_path):
    report = correct_json(world("interior"), "--compensate")
    assert report["scene_kind"] == "interior" and report["force"] is False
    assert report["ratio_mode"] == "fitted"
    assert "not_daylight" in warning_names(report)
    assert report["scale"] == 1
    assert report["sun_flux_corrected_lx"] == report["sun_flux_measured_lx"]
    # The lights written are the sources as detected.
    lights = tmp_path / "lights.json"
    assert run("correct", world("interior"), "--compensate", "--lights", lights).returncode == 0
    detected = json.loads(run("analyze", "--json", world("interior")).stdout)["sources"]
    written = json.loads(lights.read_text())["sources"]
    assert [s["illuminance_normal"] for s in written] == pytest.approx(
        [s["illuminance_normal"] for s in detected], rel=1e-12)
    # The text says what the panorama is and what --force would do; exit 0.
    text = run("correct", world("interior"), "--compensate")
    assert text.returncode == 0, text.stderr
    assert re.search(r"warning: not_daylight: the panorama is interior \(confidence 0\.\d\d\): "
                     r"the sources were left as measured; --force corrects them anyway",
                     text.stdout), text.stdout


def test_force_corrects_an_interior_and_keeps_the_warning():
    # Interior's sky fits an overcast CIE type, which has no direct-sun
    # ratio: the default target leaves its sun as measured even when forced
    # (no_sun_target), so the paper's fixed 4 is the target here.
    kept = correct_json(world("interior"), "--compensate", "--ratio", "4")
    assert kept["scale"] == 1 and kept["scale_asked"] > 1
    forced = correct_json(world("interior"), "--compensate", "--ratio", "4", "--force")
    assert forced["force"] is True
    assert "not_daylight" in warning_names(forced)
    assert forced["scale"] > 1
    assert forced["scale"] == pytest.approx(forced["scale_asked"], rel=1e-12)
    assert forced["scale"] == pytest.approx(kept["scale_asked"], rel=1e-12)
    assert forced["scale"] == pytest.approx(4.0 / forced["ratio_before"], rel=1e-9)
    assert "--force" in warning(forced, "not_daylight")["detail"]
    fitted = correct_json(world("interior"), "--compensate", "--force")
    assert fitted["sky_cie_type"] <= 5 and fitted["sky_cie_condition"] == "overcast"
    assert "no_sun_target" in warning_names(fitted) and fitted["scale"] == 1
    # The text says the correction asked more than it applied.
    text = run("correct", world("interior"), "--compensate", "--ratio", "4").stdout
    assert "(scale 1; the correction asked %.4g)" % kept["scale_asked"] in text


@pytest.mark.parametrize("name", ["studio", "night"])
def test_studio_and_night_are_left_as_measured(name):
    report = correct_json(world(name), "--compensate", "--ratio", "4")
    assert report["scene_kind"] == KINDS[name]
    assert "not_daylight" in warning_names(report) and report["scale"] == 1


def test_the_default_target_is_the_fitted_skys_own_ratio():
    default = correct_json(world("forest"), "--compensate")
    assert default["scene_kind"] == "daylight_sun" and "not_daylight" not in warning_names(default)
    assert default["ratio_mode"] == "fitted"
    assert 11 <= default["sky_cie_type"] <= 15 and default["sky_cie_condition"] == "clear"
    assert default["target_ratio"] == pytest.approx(default["sky_ratio"], rel=1e-12)
    # A clear fitted type stands for the IES clear sky.
    assert default["sky_ratio"] == pytest.approx(default["ies_ratio"], rel=1e-9)
    assert default["scale"] == pytest.approx(default["target_ratio"] / default["ratio_before"],
                                             rel=1e-9)
    assert default["scale"] == pytest.approx(default["scale_asked"], rel=1e-12)
    explicit = correct_json(world("forest"), "--compensate", "--ratio", "fitted")
    assert explicit["ratio_mode"] == "fitted" and explicit["scale"] == default["scale"]
    ies = correct_json(world("forest"), "--compensate", "--ratio", "ies")
    assert ies["ratio_mode"] == "ies"
    assert ies["target_ratio"] == pytest.approx(ies["ies_ratio"], rel=1e-12)
    fixed = correct_json(world("forest"), "--compensate", "--ratio", "4")
    assert fixed["ratio_mode"] == "fixed" and fixed["target_ratio"] == 4


def test_the_papers_4_far_from_the_fitted_sky_is_warned():
    # Sunrise's sun is 8 deg up, where the clear sky's own ratio is ~0.65:
    # 4 asks six times too much.
    fitted = correct_json(world("sunrise"), "--compensate")
    assert "ratio_far_from_sky" not in warning_names(fitted)
    fixed = correct_json(world("sunrise"), "--compensate", "--ratio", "4")
    assert fixed["target_ratio"] / fixed["sky_ratio"] > 3
    far = warning(fixed, "ratio_far_from_sky")
    assert "%.2g times larger" % (fixed["target_ratio"] / fixed["sky_ratio"]) in far["detail"]
    assert "--ratio fitted" in far["detail"]
    text = run("correct", world("sunrise"), "--compensate", "--ratio", "4").stdout
    assert "warning: ratio_far_from_sky: the target ratio 4 (fixed)" in text


def test_a_reconstruction_at_a_wrong_time_says_where_both_suns_were():
    common = [world("forest"), "--reconstruct", *FOREST_PLACE, "--sky-pixel", "auto"]
    right = correct_json(*common, "--time", FOREST_TIME, "--azimuth", FOREST_AZIMUTH)
    assert right["sun_position_mismatch_deg"] < 0.1
    assert "sun_position_mismatch" not in warning_names(right)
    assert right["fit_change"] is None

    wrong = correct_json(*common, "--time", WRONG_TIME)
    assert wrong["sun_position_mismatch_deg"] > 5
    given = wrong["sun_position_given"]
    # The model sun at the given time is the one `sunlit sunpos` gives.
    sunpos = json.loads(run("sunpos", *FOREST_PLACE, "--time", WRONG_TIME, "--json").stdout)
    assert given["model_elevation_deg"] == pytest.approx(sunpos["elevation_deg"], abs=1e-9)
    assert given["model_azimuth_deg"] == pytest.approx(sunpos["azimuth_deg"], abs=1e-9)
    assert given["detected_elevation_deg"] == pytest.approx(right["detected_sun_elevation_deg"],
                                                            abs=1e-9)
    assert given["angle_deg"] == wrong["sun_position_mismatch_deg"]
    detail = warning(wrong, "sun_position_mismatch")["detail"]
    assert "elevation %.2f deg" % given["model_elevation_deg"] in detail
    assert "elevation %.2f deg" % given["detected_elevation_deg"] in detail
    assert "--fit" in detail

    fitted = correct_json(*common, "--time", WRONG_TIME, "--fit")
    assert "sun_position_mismatch" in warning_names(fitted)
    change = fitted["fit_change"]
    assert change["time_shift_minutes"] == fitted["time_shift_minutes"]
    minutes = round(abs(change["time_shift_minutes"]))
    assert change["time_shift"] == "%s%d h %02d min" % (
        "-" if change["time_shift_minutes"] < 0 else "+", minutes // 60, minutes % 60)
    assert change["hdri_azimuth_given_deg"] == 0
    assert change["hdri_azimuth_fitted_deg"] == fitted["hdri_azimuth_deg"]
    assert change["residual_deg"] < 0.1
    assert "the fit moved the time by %s" % change["time_shift"] in \
        warning(fitted, "sun_position_mismatch")["detail"]
    text = run(*["correct", *common, "--time", WRONG_TIME, "--fit"]).stdout
    assert "(shift %s)" % change["time_shift"] in text
    assert "warning: sun_position_mismatch: at the given time" in text


def test_a_reconstruction_of_an_interior_is_left_as_measured():
    # The interior's "sun" (a lamp 57 deg up) is higher than the model sun
    # ever gets at 48 N in September: the model has no answer, which is no
    # failure for a map the correction does not apply to.
    report = correct_json(world("interior"), "--reconstruct", *FOREST_PLACE, "--time",
                          "2024-09-20T12:00+02:00", "--fit", "--sky-pixel", "auto")
    assert report["scene_kind"] == "interior" and "not_daylight" in warning_names(report)
    assert report["scale"] == 1 and report["model_answered"] is False
    assert report["sun_flux_measured_lx"] > 0
    assert report["sun_flux_corrected_lx"] == report["sun_flux_measured_lx"]
    assert report["fitted_time"] is None and report["fit_change"] is None
    assert report["sun_position_given"]["detected_elevation_deg"] > 50


def test_probe_says_why_a_compensated_interior_looks_extracted(tmp_path):
    result = run("probe", world("interior"), "-o", tmp_path / "p.png", "--mode", "compensate",
                 "--width", "64", "--samples", "4", "--threads", "2")
    assert result.returncode == 0, result.stderr
    assert "sources x 1 " in result.stdout
    assert "warning: not_daylight: the panorama is interior" in result.stdout


@pytest.mark.parametrize("value", ["fited", "0", "-4", "nan"])
def test_a_ratio_that_is_neither_a_word_nor_a_positive_number_is_a_usage_error(value):
    result = run("correct", "/nonexistent/never-read.exr", "--compensate", "--ratio", value)
    assert result.returncode == 2
    first = result.stderr.splitlines()[0]
    assert "--ratio expects fitted, ies or a number > 0" in first and value in first
    assert "never-read" not in result.stderr
