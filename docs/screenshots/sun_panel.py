"""Screenshots of the sun panel for docs/addon.md at the Properties
editor's default width: Blender with its UI under a virtual X server,
the factory layout in a window 1920 px wide (the Properties editor 333 px
wide, as in a 1920 x 1080 window; a taller screen only makes it taller),
forest.exr analysed with Compensate, then with Reconstruct.

    xvfb-run -a -s "-screen 0 1920x3400x24" blender --factory-startup START.blend \
        -P docs/screenshots/sun_panel.py

(START.blend: a file saved from the factory startup, so that no splash
screen covers the panel and the layout is the factory one.) Writes
docs/screenshots/sun-panel-compensate.png and sun-panel-reconstruct.png
(the Properties editor alone), prints the editor's size, and quits; exit
status 3 when the editor is not at the default width. Not a test."""

import os
import sys

import bpy

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
OUT = os.path.join(ROOT, "docs", "screenshots")
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
import sun_checks  # noqa: E402  (the tests' world builder)

# The factory layout's Properties editor in a 1920 px wide window (measured
# in 3.4.1: 333 px, its main region 303 px; readout_text.DEFAULT_REGION_PX).
DEFAULT_AREA_PX = 333

sun_checks.sunlit.register()
world = sun_checks.world(bpy.data.images.load(sun_checks.FOREST), 30.0, 1.0, name="forest")


def properties():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "PROPERTIES")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region


def compensate():
    window, area, region = properties()
    print("sun_panel: window %d x %d, Properties editor %d x %d, its region %d px wide"
          % (window.width, window.height, area.width, area.height, region.width), flush=True)
    if area.width != DEFAULT_AREA_PX:
        print("sun_panel: the Properties editor is not at its default width %d px"
              % DEFAULT_AREA_PX, flush=True)
        os._exit(3)
    world.sunlit.mode = "COMPENSATE"
    world.sunlit.compensation_ratio = "IES"
    bpy.ops.sunlit.analyze_world()
    area.spaces.active.context = "WORLD"
    area.tag_redraw()


def shoot(name):
    window, area, region = properties()
    with bpy.context.temp_override(window=window, screen=window.screen, area=area,
                                   region=region):
        bpy.ops.screen.screenshot_area(filepath=os.path.join(OUT, name))
    print("sun_panel: wrote %s" % os.path.join(OUT, name), flush=True)


def reconstruct():
    s = world.sunlit
    s.mode = "RECONSTRUCT"
    s.location = "COORDINATES"
    s.latitude, s.longitude = 48.0, 8.0
    s.date, s.time = "2024-09-20", "09:00"
    s.utc_offset_mode, s.utc_offset = "VALUE", 2.0
    s.fit = True
    bpy.ops.sunlit.analyze_world()


def redraw():
    # Nothing moves under a virtual X server, so nothing asks for a redraw.
    properties()[1].tag_redraw()


def first():
    shoot("sun-panel-compensate.png")


def last():
    shoot("sun-panel-reconstruct.png")
    os._exit(0)


# One step per timer, a second apart, so that Blender draws in between; a
# few redraws before each picture, as a panel that appears or grows takes
# more than one redraw to settle into its place.
for delay, step in ((2.0, compensate), (3.0, redraw), (4.0, redraw), (5.0, first),
                    (6.0, reconstruct), (7.0, redraw), (8.0, redraw), (9.0, redraw),
                    (10.0, last)):
    bpy.app.timers.register(step, first_interval=delay)
bpy.app.timers.register(lambda: os._exit(3), first_interval=60.0)  # never hang
