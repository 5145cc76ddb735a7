"""Screenshots of Sunlit's panels for docs/addon.md, taken by Blender with a
window (under Xvfb: bench/blender/screenshots.sh): the Render properties
with Sunlit as the engine, the World properties with the sun panel after
Analyze (the demo car under forest.exr, its sun compensated), and the
Material properties of the car paint.

    blender --factory-startup -P bench/blender/screenshots.py -- --out docs/img

Each step runs from a timer, so that Blender has drawn its window first;
the window's largest area becomes a Properties editor and is captured
with bpy.ops.screen.screenshot_area. Quits when done (exit status 1 on error).
"""

import argparse
import os
import sys
import traceback

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import car_scene  # noqa: E402

STATE = {"steps": [], "out": None, "failed": False}


def properties_area():
    """The window's largest area, made a Properties editor (the default
    layout's Properties editor is too narrow to read; maximising it with
    screen_full_area crashes Blender 3.4 under Mesa's software GL)."""
    window = bpy.context.window_manager.windows[0]
    area = max(window.screen.areas, key=lambda a: a.width * a.height)
    if area.type != "PROPERTIES":
        area.type = "PROPERTIES"
    return window, area


def setup():
    scene = car_scene.build("pictures", hdri=car_scene.bundled("forest"), strength=1.0,
                            rotation_deg=car_scene.SIDE_LIGHT_ROTATION_DEG["forest"],
                            width=640, height=480)
    car_scene.set_sunlit(scene, 128, mode="COMPENSATE")
    body = bpy.data.objects["Body"]
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj is body)
    bpy.context.view_layer.objects.active = body
    result = bpy.ops.sunlit.analyze_world()
    print("screenshots: analyze_world %s" % result)
    properties_area()  # the editor's tabs exist once it has been drawn: next step


def show(context_name, open_panels=()):
    def step():
        window, area = properties_area()
        area.spaces.active.context = context_name
        STATE["open"] = open_panels
    return step


def scroll_to_end():
    """Scroll the editor to its last panel (the material tab's Surface
    panel lists every Principled input before Sunlit's panel)."""
    window, area = properties_area()
    region = next(r for r in area.regions if r.type == "WINDOW")
    with bpy.context.temp_override(window=window, area=area, region=region):
        for _ in range(6):
            bpy.ops.view2d.scroll_down(page=True)


def capture(name):
    def step():
        window, area = properties_area()
        path = os.path.join(STATE["out"], name)
        with bpy.context.temp_override(window=window, area=area):
            bpy.ops.screen.screenshot_area(filepath=path)
        print("screenshots: wrote %s" % path)
    return step


def run_next():
    if not STATE["steps"]:
        bpy.ops.wm.quit_blender()
        return None
    step = STATE["steps"].pop(0)
    print("screenshots: step %s" % getattr(step, "__qualname__", step), flush=True)
    try:
        step()
    except Exception:
        traceback.print_exc()
        STATE["failed"] = True
        sys.stdout.flush()
        os._exit(1)
    return 1.5  # seconds until the next step: time to redraw


def main():
    parser = argparse.ArgumentParser(description="screenshots of Sunlit's panels")
    parser.add_argument("--out", default=os.path.join(car_scene.ROOT, "docs", "img"))
    args = parser.parse_args(car_scene.script_arguments())
    STATE["out"] = os.path.abspath(args.out)
    os.makedirs(STATE["out"], exist_ok=True)
    car_scene.enable_sunlit()
    # The pointer rests in the middle of the virtual screen: no tooltips.
    bpy.context.preferences.view.show_tooltips = False
    STATE["steps"] = [setup,
                      show("RENDER"), capture("panel-render.png"),
                      show("WORLD"), capture("panel-world.png"),
                      show("MATERIAL"), scroll_to_end, capture("panel-material.png")]
    bpy.app.timers.register(run_next, first_interval=2.0)


main()
