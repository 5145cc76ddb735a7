"""Screenshots of the sun panel for docs/addon.md: Blender with its UI
under a virtual X server, the World properties full-window, forest.exr
analysed with Compensate, then with Reconstruct.

    xvfb-run -a -s "-screen 0 900x2000x24" blender --factory-startup START.blend \
        -P docs/screenshots/sun_panel.py

(START.blend: any saved file, so that no splash screen covers the panel.)
Writes docs/img/sun-panel-compensate.png and sun-panel-reconstruct.png, and
quits. Not a test."""

import os
import sys

import bpy

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
OUT = os.path.join(ROOT, "docs", "img")
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
import sun_checks  # noqa: E402  (the tests' world builder)

sun_checks.sunlit.register()
world = sun_checks.world(bpy.data.images.load(sun_checks.FOREST), 30.0, 1.0, name="forest")


def properties():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "PROPERTIES")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region


def compensate():
    world.sunlit.mode = "COMPENSATE"
    bpy.ops.sunlit.analyze_world()
    window, area, region = properties()
    area.spaces.active.context = "WORLD"
    with bpy.context.temp_override(window=window, screen=window.screen, area=area,
                                   region=region):
        bpy.ops.screen.screen_full_area()


def shoot(name):
    window, area, region = properties()
    with bpy.context.temp_override(window=window, screen=window.screen, area=area,
                                   region=region):
        bpy.ops.screen.screenshot_area(filepath=os.path.join(OUT, name))


def reconstruct():
    shoot("sun-panel-compensate.png")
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


def last():
    shoot("sun-panel-reconstruct.png")
    os._exit(0)


# One step per timer, a second apart, so that Blender draws in between.
for delay, step in ((2.0, compensate), (4.0, reconstruct), (5.0, redraw), (6.0, last)):
    bpy.app.timers.register(step, first_interval=delay)
bpy.app.timers.register(lambda: os._exit(3), first_interval=60.0)  # never hang
