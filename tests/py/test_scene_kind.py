"""The panorama classification (sunlit_classify_scene) through the binding, on
the panoramas users light with: Blender's eight bundled worlds and the
synthetic scenes of scene_panoramas.py (a room with ceiling lamps and a
window, a studio of softboxes, CIE skies with and without their sun, a
sunset, nights), each written to a half-float EXR and read back as a user's
file would be. Every map is its kind; compensation leaves every map that is
not daylight as measured with not_daylight, and forced it scales with the
warning kept; the evidence behind each verdict holds physically."""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "addon"))
from sunlit import native  # noqa: E402
import scene_panoramas  # noqa: E402

WORLDS = "/usr/share/blender/datafiles/studiolights/world"
# Blender's bundled worlds and the kind each one shows (docs/correction.md,
# "What kind of panorama": the sun of sunrise.exr is 8 deg up, above the
# twilight's 5; courtyard's sky is open but holds no sun).
BUNDLED = {"city.exr": "daylight_sun", "courtyard.exr": "daylight_no_sun",
           "forest.exr": "daylight_sun", "interior.exr": "interior", "night.exr": "night",
           "studio.exr": "studio", "sunrise.exr": "daylight_sun", "sunset.exr": "twilight"}
DAYLIGHT = {"daylight_sun", "twilight"}


def _bundled(name):
    path = os.path.join(WORLDS, name)
    if not os.path.exists(path):
        pytest.skip("Blender's bundled worlds (package blender-data) are not installed")
    return native.Image.load(path)


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """name -> (Image read back from its EXR, the kind it was built as)."""
    folder = tmp_path_factory.mktemp("kinds")
    maps = {}
    for name, build in scene_panoramas.ALL:
        rgb, nits, kind = build(seed=1, width=512)
        path = str(folder / (name + ".exr"))
        scene_panoramas.write_exr(path, rgb, nits)
        maps[name] = (native.Image.load(path), kind)
    return maps


def _classified(image):
    with native.detect(image) as found:
        return native.classify(image, found), len(found.sources)


@pytest.mark.parametrize("name", sorted(BUNDLED))
def test_bundled_world_is_its_kind(name):
    scene, _ = _classified(_bundled(name))
    assert scene["kind"] == BUNDLED[name], (name, scene)
    assert 0.5 <= scene["confidence"] <= 1.0
    assert scene["evidence"], name


def test_every_synthetic_panorama_is_its_kind(synthetic):
    wrong = {}
    for name, (image, kind) in synthetic.items():
        scene, _ = _classified(image)
        if scene["kind"] != kind:
            wrong[name] = (kind, scene["kind"], scene["evidence"])
    assert not wrong
    kinds = {kind for _, kind in synthetic.values()}
    assert kinds == set(native.SCENE_KINDS)  # every kind is tried


def _compensated(image, **options):
    with native.detect(image) as found:
        if not found.sources:
            return None
        return native.compensate(image, found, **options)


def _every_map(synthetic):
    for name in sorted(BUNDLED):
        path = os.path.join(WORLDS, name)
        if os.path.exists(path):
            yield name, native.Image.load(path), BUNDLED[name]
    for name, (image, kind) in sorted(synthetic.items()):
        yield name, image, kind


def test_compensation_leaves_what_is_not_daylight_as_measured(synthetic):
    """The add-on's default ratio (the fitted sky's) and the paper's 4:1: a
    map that is not daylight keeps scale 1 and says why; forced, it gets
    the scale the target asked and the warning stays."""
    for name, image, kind in _every_map(synthetic):
        for ratio in ("fitted", 4.0, "ies"):
            try:
                result = _compensated(image, ratio=ratio)
            except native.SunlitError as error:
                # The IES ratio has no answer for a lamp at the horizon.
                assert ratio == "ies" and "elevation" in str(error), (name, error)
                continue
            if result is None:
                continue  # no source: nothing to correct
            assert result["scene_kind"] == kind, name
            if kind in DAYLIGHT:
                assert "not_daylight" not in result["warnings"], name
                assert result["scale"] == result["scale_asked"], name
                continue
            assert result["scale"] == 1.0, (name, ratio, result["scale"])
            assert "not_daylight" in result["warnings"], (name, ratio)
            assert result["sun_flux_corrected_lx"] == result["sun_flux_measured_lx"]
            forced = _compensated(image, ratio=ratio, force=True)
            assert forced["scale"] == pytest.approx(result["scale_asked"], rel=1e-12)
            assert "not_daylight" in forced["warnings"]


def test_interior_lamp_was_multiplied_before_and_is_not_now():
    """The issue's measurement: the add-on's IES ratio took interior.exr's
    ceiling lamp for a sun and multiplied it x2.77."""
    image = _bundled("interior.exr")
    forced = _compensated(image, ratio="ies", force=True)
    assert forced["scale"] == pytest.approx(2.77, rel=0.01)
    now = _compensated(image, ratio="ies")
    assert now["scale"] == 1.0 and now["scene_kind"] == "interior"


def test_forest_is_still_compensated_to_its_fitted_clear_sky():
    image = _bundled("forest.exr")
    result = _compensated(image, ratio="fitted")
    assert result["scene_kind"] == "daylight_sun"
    assert 11 <= result["sky_cie_type"] <= 15
    ies = native.daylight(result["sun_elevation_deg"])["ratio"]
    assert result["target_ratio"] == pytest.approx(ies, rel=1e-12)
    assert result["scale"] > 10.0


def test_a_dimmed_clear_sky_sun_is_restored(synthetic):
    """The round trip the correction exists for, through the fitted sky: a
    clear sky whose sun the map holds at an eighth of the IES sun."""
    options = dict(width=512, cie_type=12, sun_elevation_deg=35.0, sun_azimuth_deg=180.0)
    with_sun, _ = native.render_sky(include_sun=True, **options)
    without_sun, _ = native.render_sky(include_sun=False, **options)
    sky_only = without_sun.to_array()
    dimmed = sky_only + (with_sun.to_array() - sky_only) / 8.0
    image = native.Image.from_array(dimmed.astype(np.float32), nits_per_unit=1.0)
    result = _compensated(image, ratio="fitted")
    assert result["scene_kind"] == "daylight_sun"
    assert result["scale"] == pytest.approx(8.0, rel=0.02)
    e_dn = native.daylight(35.0)["e_direct_normal_lx"]
    assert result["sun_flux_corrected_lx"] == pytest.approx(e_dn, rel=0.02)


def test_evidence_holds_physically(synthetic):
    """The figures behind the verdicts, against what they measure."""
    image, _ = synthetic["cie_clear_with_sun"]
    scene, _ = _classified(image)
    assert "solar_disc" in scene["evidence"]
    assert scene["sun_contrast"] > 1e3 and scene["sun_core_radius_deg"] < 1.5
    assert scene["sky_daylight_distance"] < 0.02 and scene["sky_cct_k"] > 6000.0
    assert scene["second_source_share"] == 0.0
    assert scene["light_concentration"] < 0.4
    image, _ = synthetic["studio_softboxes_cyclorama"]
    scene, _ = _classified(image)
    assert scene["light_concentration"] > 0.65 and scene["median_over_mean"] < 0.1
    image, _ = synthetic["night_street_lamp"]
    scene, _ = _classified(image)
    assert scene["calibrated"] and scene["sky_luminance_nits"] < 1.0
    assert "dark_sky" in scene["evidence"]
    for name in scene["evidence"]:
        assert len(native.scene_evidence_text(name)) > 30
    with pytest.raises(KeyError):
        native.scene_evidence_text("not_evidence")


def test_classification_refuses_a_map_that_was_not_detected():
    small = native.Image.from_array(np.ones((8, 16, 3), np.float32))
    other = native.Image.from_array(np.ones((16, 32, 3), np.float32))
    with native.detect(small) as found:
        with pytest.raises(native.SunlitError, match="not the one detected"):
            native.classify(other, found)
