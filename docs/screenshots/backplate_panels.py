"""Screenshots of the panels of the backplate workflow for docs/addon.md
("The car on its backplate, step by step"), at the Properties editor's
default width: Blender with its UI under a virtual X server, the factory
layout in a window 1920 px wide, the engine tests' scene
(engine_testing.build_scene) with its ground a shadow catcher, the film
transparent with Transparent Glass, the light passes and Cryptomatte on.

    xvfb-run -a -s "-screen 0 1920x3400x24" blender --factory-startup START.blend \\
        -P docs/screenshots/backplate_panels.py

(START.blend: a file saved from the factory startup, so that no splash
screen covers the panels.) Writes docs/screenshots/backplate-render.png
(Render properties: Sampling, Denoise, Film), backplate-view-layer.png
(View Layer properties: Passes) and backplate-object.png (Object
properties of the ground: Sunlit Visibility), each cut below its last
panel, and quits; exit status 3
when the editor is not at the default width. Not a test."""

import os
import sys

import bpy

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
OUT = os.path.join(ROOT, "docs", "screenshots")
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
import engine_testing as et  # noqa: E402  (puts the add-on on sys.path)

DEFAULT_AREA_PX = 333  # the factory layout's Properties editor, 1920 px wide (sun_panel.py)

et.sunlit.register()
scene = et.build_scene(samples=64)
scene.render.film_transparent = True
scene.cycles.film_transparent_glass = True
layer = scene.view_layers[0]
layer.sunlit.use_pass_shadow_catcher = True
for flag in ("use_pass_diffuse_direct", "use_pass_diffuse_color", "use_pass_glossy_direct",
             "use_pass_glossy_color", "use_pass_emit", "use_pass_environment", "use_pass_z",
             "use_pass_mist", "use_pass_cryptomatte_object", "use_pass_cryptomatte_material"):
    setattr(layer, flag, True)
ground = next(o for o in scene.objects if o.type == "MESH" and "ground" in o.name.lower())
ground.is_shadow_catcher = True
bpy.context.view_layer.objects.active = ground
ground.select_set(True)


def properties():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "PROPERTIES")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region


def show(context):
    window, area, region = properties()
    if area.width != DEFAULT_AREA_PX:
        print("backplate_panels: the Properties editor is %d px wide, not %d"
              % (area.width, DEFAULT_AREA_PX), flush=True)
        os._exit(3)
    area.spaces.active.context = context
    area.tag_redraw()


def crop_to_panels(path, margin=24):
    """Cut the editor's empty lower part off the picture (the window is tall
    so that every panel fits; below the last panel the editor is blank)."""
    import numpy as np
    image = bpy.data.images.load(path)
    width, height = image.size
    pixels = np.array(image.pixels[:], dtype=np.float32).reshape(height, width, 4)
    # Blender stores the bottom row first; the editor's border is the last
    # rows, its tab bar the left 40 px, its scroll bar the right 16.
    blank = pixels[4, width // 2]
    busy = np.nonzero(np.abs(pixels[4:, 40:-16] - blank).max(axis=(1, 2)) > 0.02)[0] + 4
    keep = min(height, height - int(busy.min()) + margin) if busy.size else height
    cropped = bpy.data.images.new("cropped", width, keep, alpha=True)
    cropped.pixels[:] = pixels[height - keep:].ravel()
    cropped.filepath_raw = path
    cropped.file_format = "PNG"
    cropped.save()
    bpy.data.images.remove(image)
    bpy.data.images.remove(cropped)


def shoot(name):
    window, area, region = properties()
    path = os.path.join(OUT, name)
    with bpy.context.temp_override(window=window, screen=window.screen, area=area,
                                   region=region):
        bpy.ops.screen.screenshot_area(filepath=path)
    crop_to_panels(path)
    print("backplate_panels: wrote %s" % path, flush=True)


def redraw():
    properties()[1].tag_redraw()


steps = []
for context, name in (("RENDER", "backplate-render.png"),
                      ("VIEW_LAYER", "backplate-view-layer.png"),
                      ("OBJECT", "backplate-object.png")):
    steps += [lambda c=context: show(c), redraw, redraw, lambda n=name: shoot(n)]
steps.append(lambda: os._exit(0))
for index, step in enumerate(steps):
    bpy.app.timers.register(step, first_interval=2.0 + index)
bpy.app.timers.register(lambda: os._exit(3), first_interval=60.0)  # never hang
