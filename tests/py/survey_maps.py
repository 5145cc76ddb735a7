"""Small panoramas for the library survey's tests (tests/py/test_farm_survey.py
and the survey part of tests/blender/test_farm_slurm.py): model skies rendered by the library, so each
map's verdict is known from physics, and a file cut short. Not a test."""

import numpy as np

ELEVATION, AZIMUTH = 35.0, 160.0
WIDTH = 512


def clear_sky(native):
    """The CIE clear sky (type 12) with the IES sun at its true size,
    scaled to the IES levels: a visible sun whose sun:sky ratio is the IES
    clear-sky ratio at its elevation."""
    image, _ = native.render_sky(width=WIDTH, cie_type=12, sun_elevation_deg=ELEVATION,
                                 sun_azimuth_deg=AZIMUTH, include_sun=True)
    return image


def write_library(native, folder, maps):
    """Write the maps named in `maps` (relative paths) into `folder`: a name
    containing 'clear' is the clear sky, 'clipped' the clear sky clamped as
    a camera clamps it, 'overcast' the CIE overcast sky without a sun, and
    'broken' the clear sky's file cut after 400 bytes."""
    clear = clear_sky(native)
    for relative in maps:
        path = folder / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        if "clear" in relative:
            clear.write_exr(path)
        elif "clipped" in relative:
            # A camera's ceiling, as in test_detect_model_skies: 40 times the
            # brightest sky away from the sun, which keeps a small share of it.
            rgb = clear.to_array()
            ceiling = 40.0 * np.percentile(rgb[:WIDTH // 4], 99.5)
            native.Image.from_array(np.minimum(rgb, ceiling), nits_per_unit=1.0).write_exr(path)
        elif "overcast" in relative:
            overcast, _ = native.render_sky(width=WIDTH, cie_type=1, sun_elevation_deg=ELEVATION,
                                            sun_azimuth_deg=AZIMUTH, include_sun=False,
                                            condition="overcast")
            overcast.write_exr(path)
        elif "broken" in relative:
            scratch = folder / ".clear-for-broken.exr"
            clear.write_exr(scratch)
            path.write_bytes(scratch.read_bytes()[:400])
            scratch.unlink()
        else:
            raise ValueError("no such test map: %s" % relative)
