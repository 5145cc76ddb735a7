"""What the sun tests (test_sun_*.py) share: the add-on on sys.path and
registered, a list of named checks that ends the process with status 1
when one failed (Blender 3.4's --python-exit-code and the bpy 5.0 module,
which has none, alike), the CLI beside the library, synthetic panoramas.

Not a test itself (build.sh runs tests/blender/test_*.py only)."""

import math
import os
import sys
import traceback

import bpy
import numpy as np

ROOT = os.environ.get("SUNLIT_ROOT", os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import blender_probe  # noqa: E402
import sunlit  # noqa: E402

WORLDS = "/usr/share/blender/datafiles/studiolights/world"
FOREST = os.path.join(WORLDS, "forest.exr")
LUMA = np.array([0.2126, 0.7152, 0.0722])


def cli():
    """The sunlit command built with the library the tests load."""
    library = os.environ.get("SUNLIT_LIBRARY")
    folder = os.path.dirname(library) if library else os.path.join(ROOT, "build")
    return os.path.join(folder, "sunlit")


class Checks:
    def __init__(self, title):
        self.title = title
        self.passed = 0
        self.failed = []

    def check(self, name, condition, detail=""):
        if condition:
            self.passed += 1
            print("ok   %s" % name)
        else:
            self.failed.append(name)
            print("FAIL %s %s" % (name, detail))

    def refused(self, name, call, needle, error=RuntimeError, raised_name=None):
        """Check that call() raises `error` (an operator's RuntimeError by
        default) whose message holds `needle`: fails `name` when it returns,
        checks `raised_name` (default `name`) on the message when it raises.
        Any other exception escapes, as from the case itself."""
        try:
            call()
        except error as exception:
            self.check(raised_name or name, needle in str(exception), str(exception))
            return
        self.check(name, False)

    def run(self, *cases):
        """Run each case (a function of this Checks); an exception fails the
        case and the others still run. Exits 1 on any failure."""
        sunlit.register()
        try:
            for case in cases:
                try:
                    case(self)
                except Exception:  # a broken case is a failure, not the end of the run
                    traceback.print_exc()
                    self.failed.append(case.__name__ + " raised")
        finally:
            sunlit.unregister()
        print("%s: %d passed, %d failed" % (self.title, self.passed, len(self.failed)))
        for name in self.failed:
            print("  failed: %s" % name)
        sys.stdout.flush()
        if self.failed:
            sys.exit(1)


def reconstruct_forest_setting(settings):
    """The place and clock time the tests reconstruct forest.exr at: 48 N
    8 E, 2024-09-20 09:00 at UTC+2 (the sun then stands east-south-east,
    near the map's own), mode and fit left to the caller."""
    settings.location = "COORDINATES"
    settings.latitude, settings.longitude = 48.0, 8.0
    settings.date, settings.time = "2024-09-20", "09:00"
    settings.utc_offset_mode, settings.utc_offset = "VALUE", 2.0


def relative(a, b):
    """|a - b| / |b| (elementwise max for sequences)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))


def sun_panorama(width=256, elevation=35.0, azimuth=120.0, radius=2.0, peak=2000.0):
    """A sky of radiance 1 over a ground of 0.2 with one bright disc, top
    row first (the library's order), H x W x 3 float32."""
    height = width // 2
    v = (np.arange(height) + 0.5) / height
    u = (np.arange(width) + 0.5) / width
    theta = np.pi * v[:, None]                 # polar angle from the zenith
    phi = np.pi * (1.0 - 2.0 * u)[None, :]     # Blender: u = 0.5 looks along +X, u grows to -Y
    x = np.sin(theta) * np.cos(phi)
    y = np.sin(theta) * np.sin(phi)
    z = np.cos(theta) * np.ones_like(phi)
    e, a = math.radians(elevation), math.radians(azimuth)
    centre = (math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e))
    cos_angle = x * centre[0] + y * centre[1] + z * centre[2]
    rgb = np.where(z >= 0.0, 1.0, 0.2).astype(np.float32)
    rgb = np.where(cos_angle > math.cos(math.radians(radius)), peak, rgb).astype(np.float32)
    return np.repeat(rgb[:, :, None], 3, axis=2)


# A world showing an image data-block through a Mapping node (Point, Z
# rotation) and a Background: world(image, rotation_deg, strength, name=...).
world = blender_probe.show_world
