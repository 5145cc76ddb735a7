"""The sky-pixel pick end to end, with Blender's UI (not part of
./build.sh test, which runs without a display):

    xvfb-run -a -s "-screen 0 1280x1024x24" blender --factory-startup \
        --enable-event-simulate START.blend -P tests/blender/gui/pick_sky_pixel.py

(START.blend: any saved file, so no splash screen takes the click.) The
largest area becomes an Image Editor showing a panorama; the panel's Pick
Sky Pixel operator is invoked; a simulated left click lands on a chosen
pixel (view2d.view_to_region of its centre); world.sunlit.sky_pixel must
be that pixel's (u, v) in the library's frame (v = 0 at the top row).
Prints PASS or FAIL and exits 0 or 1."""

import os
import sys

import bpy

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                     ".."))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
import sun_checks  # noqa: E402

sun_checks.sunlit.register()
IMAGE = bpy.data.images.load(sun_checks.FOREST)
world = sun_checks.world(IMAGE, 0.0, 1.0, name="pick")
# Pixels (column, row from the top) to click, each at an Image Editor zoom:
# 1.25:1, 2:1 and 3:1 around the image's centre. (At 1:1 the image sits at
# half a screen pixel, so every screen pixel's centre falls on an image
# pixel's edge: either neighbour would be a fair answer.)
PICKS = [(700, 60, 1.25), (600, 200, 2.0), (450, 300, 3.0)]
state = {"results": [], "got": []}


def editor():
    window = bpy.context.window_manager.windows[0]
    area = max(window.screen.areas, key=lambda a: a.width * a.height)
    return window, area, next(r for r in area.regions if r.type == "WINDOW")


def show():
    window, area, region = editor()
    area.type = "IMAGE_EDITOR"
    area.spaces.active.image = IMAGE


def invoker(zoom):
    def invoke():
        window, area, region = editor()
        with bpy.context.temp_override(window=window, area=area, region=region):
            bpy.ops.image.view_all(fit_view=False)
            if zoom:
                bpy.ops.image.view_zoom_ratio(ratio=zoom)
            state["results"].append(bpy.ops.sunlit.pick_sky_pixel("INVOKE_DEFAULT"))
    return invoke


def _screen_pixel(region, target, axis, size):
    """The region pixel (an int) whose centre shows image pixel `target`
    (column, or row from the bottom, along `axis`), away from its edges:
    at zoom 1 the centres of screen pixels can fall exactly on image pixel
    edges, where either neighbour is a fair answer."""
    a = region.view2d.region_to_view(0.0, 0.0)[axis] * size
    b = region.view2d.region_to_view(1000.0, 1000.0)[axis] * size
    per_pixel = (b - a) / 1000.0  # image pixels per screen pixel
    p = int((target + 0.5 - a) / per_pixel - 0.5)
    for candidate in (p, p + 1, p - 1, p + 2):
        shown = a + (candidate + 0.5) * per_pixel
        if int(shown) == target and 0.05 < shown - target < 0.95:
            return candidate
    raise RuntimeError("no screen pixel shows image pixel %d cleanly" % target)


def clicker(column, row):
    def click():
        window, area, region = editor()
        width, height = IMAGE.size
        rx = _screen_pixel(region, column, 0, width)
        ry = _screen_pixel(region, height - 1 - row, 1, height)  # rows from the bottom
        wx, wy = region.x + rx, region.y + ry
        window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=wx, y=wy)
        window.event_simulate(type="LEFTMOUSE", value="PRESS", x=wx, y=wy)
        window.event_simulate(type="LEFTMOUSE", value="RELEASE", x=wx, y=wy)
    return click


def record():
    state["got"].append(tuple(world.sunlit.sky_pixel))


def check():
    width, height = IMAGE.size
    ok = len(state["got"]) == len(PICKS)
    for (column, row, zoom), got, result in zip(PICKS, state["got"], state["results"]):
        expected = ((column + 0.5) / width, (row + 0.5) / height)
        good = (result == {"RUNNING_MODAL"} and abs(got[0] - expected[0]) < 1e-6
                and abs(got[1] - expected[1]) < 1e-6)
        ok = ok and good
        print("%s pick at zoom %s: sky pixel %s, expected %s"
              % ("PASS" if good else "FAIL", zoom or 1, got, expected))
    sys.stdout.flush()
    os._exit(0 if ok and world.sunlit.sky_pixel_mode == "PIXEL" else 1)


steps = [(1.5, show)]
for index, (column, row, zoom) in enumerate(PICKS):
    start = 2.5 + 3.0 * index
    steps += [(start, invoker(zoom)), (start + 1.0, clicker(column, row)),
              (start + 2.0, record)]
steps.append((2.5 + 3.0 * len(PICKS), check))
for delay, step in steps:
    bpy.app.timers.register(step, first_interval=delay)
bpy.app.timers.register(lambda: os._exit(3), first_interval=60.0)  # never hang
