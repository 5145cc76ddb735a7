"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this.

A sky rendered by sunlit_sky_render, shown as Blender's world through an
Environment Texture behind a Mapping node (type Point) rotated by the same
hdri_rotation_deg the sky was rendered for, must put the sun where the world
azimuth and elevation say, and carry its luminance into Cycles unchanged:
  - a narrow camera aimed at (sun_elevation, sun_azimuth) sees the disc in
    the middle of its frame;
  - aimed where the opposite rotation sign would have put it, it sees no sun;
  - aimed at the zenith it sees the zenith luminance L_z (cd/m^2, since the
    map's unit is 1 nit and the world strength is 1).
"""

import math
import os
import sys
import tempfile
import traceback

import bpy
import numpy as np

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_probe  # noqa: E402
from sunlit import native  # noqa: E402

FRAME = 48          # pixels of the probe camera's square frame
FOV_DEG = 6.0       # its field of view
SUN_ELEVATION, SUN_AZIMUTH, ROTATION = 30.0, 120.0, 40.0


def world_direction(elevation_deg, azimuth_deg):
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    return (math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e))


def show_world(panorama_path, rotation_deg):
    blender_probe.show_world(panorama_path, rotation_deg, interpolation="Closest",
                             name="sunlit-sky")


def look(direction, folder, name):
    """Render the world seen along `direction`; the frame as H x W x 3."""
    return blender_probe.look(direction, folder, name, FOV_DEG, FRAME)


def sun_offset_deg(frame, threshold):
    """Angle from the frame's centre to the centroid of pixels brighter than
    threshold, or None when there are none."""
    return blender_probe.bright_offset_deg(frame, threshold, FOV_DEG)


def main():
    failures = []
    with tempfile.TemporaryDirectory() as folder:
        image, info = native.render_sky(width=1024, cie_type=12,
                                        sun_elevation_deg=SUN_ELEVATION,
                                        sun_azimuth_deg=SUN_AZIMUTH,
                                        hdri_rotation_deg=ROTATION, include_sun=True)
        path = os.path.join(folder, "sky.exr")
        image.write_exr(path)
        show_world(path, ROTATION)
        # The disc is ~1e9 cd/m^2 against a sky of ~1e4: anything above 1e7
        # is the sun.
        threshold = 1e7
        checks = [
            ("sun where the world says",
             lambda: sun_offset_deg(look(world_direction(SUN_ELEVATION, SUN_AZIMUTH),
                                         folder, "sun"), threshold),
             lambda offset: offset is not None and offset < 0.5),
            ("no sun where the opposite rotation sign would put it",
             lambda: sun_offset_deg(look(world_direction(SUN_ELEVATION,
                                                         SUN_AZIMUTH - 2 * ROTATION),
                                         folder, "mirror"), threshold),
             lambda offset: offset is None),
        ]
        for name, measure, accept in checks:
            try:
                value = measure()
                ok = accept(value)
                print("%s  %s: %s" % ("ok  " if ok else "FAIL", name, value))
                if not ok:
                    failures.append(name)
            except Exception:
                traceback.print_exc()
                failures.append(name)
        try:
            frame = look((0.0, 0.0, 1.0), folder, "zenith")
            centre = frame[FRAME // 2 - 2:FRAME // 2 + 2, FRAME // 2 - 2:FRAME // 2 + 2]
            seen = float((centre @ np.array([0.2126, 0.7152, 0.0722])).mean())
            want = info["zenith_luminance_nits"]
            ok = abs(seen / want - 1.0) < 0.02
            print("%s  zenith luminance: Cycles %.1f, model L_z %.1f cd/m^2"
                  % ("ok  " if ok else "FAIL", seen, want))
            if not ok:
                failures.append("zenith luminance")
        except Exception:
            traceback.print_exc()
            failures.append("zenith luminance")
    print("sky world: %d failed" % len(failures))
    if failures:
        sys.exit(1)


main()
