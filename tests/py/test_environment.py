"""The environment object (module environment) through the ctypes binding.

Built from an in-memory Image (as a packed Blender image arrives: a pixel
buffer, no file) and its Extraction: the ctypes mirrors match the library's
structs, the lights sit where Blender's Mapping rotation puts the sun, the
lighting map is the residual and camera rays see the original, the sampler
and its pdf agree, the correction's scale reaches the lights, and bad input
is refused with a message.
"""

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

WIDTH, HEIGHT = 256, 128


def _el_az(elevation_deg, azimuth_deg):
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    # Azimuth from north (+Y) towards east (+X).
    return (math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e))


def _azimuth(d):
    return math.degrees(math.atan2(d[0], d[1])) % 360.0


@pytest.fixture(scope="module")
def sky():
    """A CIE clear sky with its sun at 40 deg elevation, azimuth 150, as a
    plain float buffer handed over like a packed image's pixels."""
    image, _ = native.render_sky(width=WIDTH, sun_elevation_deg=40.0,
                                 sun_azimuth_deg=150.0, supersampling=1,
                                 threads=1)
    pixels = image.to_array()
    image.close()
    buffer_image = native.Image.from_array(pixels, nits_per_unit=1.0)
    return buffer_image, pixels


def _centre(row, column):
    return native.equirect_direction((column + 0.5) / WIDTH, (row + 0.5) / HEIGHT)


def test_mirrors_match_the_library():
    lib = native.library()
    for struct, init in ((native._EnvironmentParams, "sunlit_environment_params_init"),
                         (native._EnvironmentInfo, "sunlit_environment_info_init"),
                         (native._EnvironmentLight, "sunlit_environment_light_init")):
        value = struct()
        getattr(lib, init)(native.ctypes.byref(value))
        assert value.size == native.ctypes.sizeof(struct), struct.__name__


def test_rotation_matches_the_add_on_convention():
    # world_hdri.world_direction (which needs bpy to import) turns a map
    # direction by Rz(-theta): the same formula, restated here.
    r = native.environment_rotation_z(30.0)
    d = np.array(_el_az(20.0, 70.0))
    w = r @ d
    assert _azimuth(w) == pytest.approx(100.0, abs=1e-9)
    assert w[2] == pytest.approx(d[2], abs=1e-15)
    t = math.radians(-30.0)
    expected = (d[0] * math.cos(t) - d[1] * math.sin(t),
                d[0] * math.sin(t) + d[1] * math.cos(t), d[2])
    assert np.allclose(w, expected, atol=1e-15)


def test_lights_residual_and_camera(sky):
    image, pixels = sky
    extraction = native.detect(image)
    sources = extraction.sources
    assert sources and sources[0]["is_sun"]
    env = native.Environment.create(image, extraction, hdri_rotation_deg=-50.0,
                                    strength=2.0)
    residual = extraction.residual()
    # The caller may drop its objects: the environment holds its own copy.
    extraction.close()
    lights = env.lights
    assert len(lights) == len(sources)
    sun = lights[0]
    assert sun["is_sun"]
    assert _azimuth(sun["direction"]) == pytest.approx(
        (sources[0]["azimuth_deg"] - 50.0) % 360.0, abs=1e-9)
    assert sun["cone_half_angle_deg"] == pytest.approx(sources[0]["disc_radius_deg"])
    assert np.allclose(sun["irradiance_rgb"], 2.0 * np.array(sources[0]["irradiance_rgb"]),
                       rtol=1e-12)
    r = native.environment_rotation_z(-50.0)
    # Lighting is the residual, camera rays the original, pixel for pixel.
    rows = np.arange(0, HEIGHT, 7)
    for row in rows:
        for column in range(0, WIDTH, 11):
            d = r @ np.array(_centre(row, column))
            assert np.allclose(env.eval(d), 2.0 * residual[row, column], rtol=1e-6, atol=0)
            assert np.allclose(env.eval(d, camera_ray=True), 2.0 * pixels[row, column],
                               rtol=1e-6, atol=0)
    # Where the sun is: the camera sees it, lighting rays do not.
    seen = env.eval(sun["direction"], camera_ray=True)
    lit = env.eval(sun["direction"])
    assert seen[1] > 1e3 * lit[1]
    info = env.info
    assert info["uses_extraction"] and info["light_count"] == len(lights)
    assert info["sampler_bytes"] <= 8 * WIDTH * HEIGHT
    assert info["camera_map_power"] > info["map_power"] > 0.0
    env.close()


def test_extraction_off_and_source_scale(sky):
    image, pixels = sky
    extraction = native.detect(image)
    off = native.Environment.create(image, extraction, use_extraction=False)
    assert off.lights == []
    d = np.array(_centre(30, 40))
    assert np.allclose(off.eval(d), pixels[30, 40], rtol=1e-7)
    assert off.info["map_power"] == pytest.approx(off.info["camera_map_power"], rel=1e-12)
    scaled = native.Environment.create(image, extraction, source_scale=3.5)
    assert np.allclose(scaled.lights[0]["irradiance_rgb"],
                       3.5 * np.array(extraction.sources[0]["irradiance_rgb"]), rtol=1e-12)


def test_sample_matches_pdf_and_lookup(sky):
    image, _ = sky
    env = native.Environment.create(image, hdri_rotation_deg=12.0)
    rng = np.random.default_rng(3)
    for u1, u2 in rng.random((2000, 2)):
        d, rgb, pdf = env.sample(u1, u2)
        assert pdf > 0.0 and math.isfinite(pdf)
        assert pdf == env.pdf(d)
        assert np.array_equal(rgb, env.eval(d))
        assert abs(np.dot(d, d) - 1.0) < 1e-12
    # Every sample's luminance / pdf is the map's power (zero variance: the
    # weights are luminance x solid angle), to the 32-bit cdf's resolution.
    estimates = []
    for u1, u2 in rng.random((200, 2)):
        d, rgb, pdf = env.sample(u1, u2)
        estimates.append((0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]) / pdf)
    power = env.info["map_power"]
    assert np.median(np.abs(np.array(estimates) / power - 1.0)) < 1e-6
    assert np.allclose(estimates, power, rtol=1e-2)


def test_bad_input(sky):
    image, _ = sky
    with pytest.raises(native.SunlitError) as error:
        native.Environment.create(image, rotation=np.diag([1.0, 1.0, 2.0]))
    assert "rotation" in str(error.value)
    with pytest.raises(native.SunlitError) as error:
        native.Environment.create(image, strength=float("nan"))
    assert "strength" in str(error.value)
    other = native.Image.from_array(np.ones((8, 16, 3), dtype=np.float32))
    extraction = native.detect(image)
    with pytest.raises(native.SunlitError):
        native.Environment.create(other, extraction)
    env = native.Environment.create(other)
    with pytest.raises(native.SunlitError) as error:
        env.eval((0.0, 0.0, 0.0))
    assert "zero" in str(error.value)
    with pytest.raises(native.SunlitError):
        env.sample(0.5, float("nan"))
    with pytest.raises(native.SunlitError) as error:
        env.light_sample(0, 0.5, 0.5)
    assert "out of range" in str(error.value)
    with pytest.raises(ValueError):
        native.Environment.create(other, rotation=np.eye(2))


def test_implausible_colour_lights_in_daylight():
    """A source of impossible colour (pure green) lights with its luminance
    in daylight white, as sunlit_correct_scaled_sources gives it."""
    width, height = 512, 256
    rgb = np.full((height, width, 3), 0.02, dtype=np.float32)
    centre = np.array(_el_az(45.0, 100.0))
    # Pixel centres by Blender's mapping (sunlit_equirect_direction).
    phi = 2.0 * np.pi * (0.5 - (np.arange(width) + 0.5) / width)
    elevation = np.pi * (0.5 - (np.arange(height) + 0.5) / height)
    e, p = np.meshgrid(elevation, phi, indexing="ij")
    d = np.stack([np.cos(e) * np.cos(p), np.cos(e) * np.sin(p), np.sin(e)], axis=-1)
    assert np.allclose(d[10, 20], _centre_of(10, 20, width, height))
    rgb[d @ centre > math.cos(math.radians(2.0))] = (0.0, 2e4, 0.0)
    image = native.Image.from_array(rgb)
    extraction = native.detect(image)
    source = extraction.sources[0]
    assert not source["colour_plausible"]
    env = native.Environment.create(image, extraction)
    light = env.lights[0]
    luminance = float(np.dot([0.2126, 0.7152, 0.0722], source["irradiance_rgb"]))
    assert np.allclose(light["irradiance_rgb"],
                       luminance * np.array(source["daylight_rgb"]), rtol=1e-12)
    assert light["irradiance_rgb"][0] == pytest.approx(light["irradiance_rgb"][1])
    assert light["power"] == pytest.approx(luminance, rel=1e-12)


def _centre_of(row, column, width, height):
    return native.equirect_direction((column + 0.5) / width, (row + 0.5) / height)


def test_interpolation_through_the_binding():
    """Linear reproduces a pixel at its centre and blends halfway between
    two; the default is Closest; an unknown name is refused."""
    pixels = np.zeros((4, 8, 3), dtype=np.float32)
    pixels[1, 2] = (4.0, 2.0, 1.0)
    image = native.image_from_buffer(pixels)
    centre = native.equirect_direction((2.5) / 8.0, (1.5) / 4.0)
    between = native.equirect_direction((3.0) / 8.0, (1.5) / 4.0)
    with native.Environment.create(image, interpolation="LINEAR") as linear, \
            native.Environment.create(image) as closest:
        assert np.allclose(linear.eval(centre), (4.0, 2.0, 1.0), rtol=1e-5)
        assert np.allclose(linear.eval(between), (2.0, 1.0, 0.5), rtol=1e-5)
        assert np.allclose(closest.eval(between), (0.0, 0.0, 0.0))
        assert linear.pdf(between) > 0.0  # the footprint covers the blend
    with pytest.raises(ValueError, match="interpolation"):
        native.Environment.create(image, interpolation="BLURRY")


def test_remap_through_the_binding():
    """A mirror in z (scale (1, 1, -1)) flips the rows; the nits carry over."""
    rng = np.random.default_rng(3)
    pixels = rng.uniform(0.1, 2.0, size=(4, 8, 3)).astype(np.float32)
    image = native.image_from_buffer(pixels)
    with native.equirect_remap(image, np.diag([1.0, 1.0, -1.0]), (0.0, 0.0, 0.0)) as out:
        assert out.width == 8 and out.height == 4
        assert np.array_equal(out.to_array(), pixels[::-1])
