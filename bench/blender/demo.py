"""The Blender part of `./build.sh demo`: the demo car (car paint, chrome,
glass; textured tyres with a tread normal map, a decal with alpha on its
flank, an asphalt ground of albedo and ORM images: demo_textures.py) under
Blender's bundled forest.exr, rendered by Sunlit with the sun
recovered (world.sunlit.mode 'COMPENSATE', the default: the sun raised to
the IES clear-sky sun:sky ratio for its elevation), headless.

    blender -b --factory-startup -P bench/blender/demo.py -- --out out [--quick]

Writes into --out:
    demo-car.blend          the scene, with its Sunlit settings (render it
                            again with `blender -b out/demo-car.blend -E SUNLIT -f 1`
                            once the add-on is installed)
    demo-car.png, .exr      the render (PNG: Standard view, exposed so the
                            median is mid grey; EXR: linear, as rendered)
    demo-car-sun.json       the sun report: sources, mode, measured and
                            corrected flux, sun:sky ratio and target, warnings
    demo-car-before-after.png   Sunlit with extraction only (mode OFF)
                            beside Sunlit with the sun compensated
    demo-car-composite.png  the car shot composited over its backplate, as
                            an artist does it: the ground a shadow catcher
                            with Film Transparent and the Shadow Catcher
                            pass on; backplate (the HDRI as the camera sees
                            it) x the pass, then the car (Combined) over it;
                            beside the backplate and the pass
Cycles-free; exit status 1 when a step fails.
"""

import argparse
import json
import math
import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import car_scene  # noqa: E402  (puts the add-on on sys.path)
import demo_textures  # noqa: E402
import exr_layers  # noqa: E402
import strip  # noqa: E402
from sunlit import compat  # noqa: E402

HDRI = "forest"


def save_render(scene, path, file_format):
    """Save the Render Result in `file_format` (the scene's view settings
    apply to PNG, not to EXR)."""
    settings = scene.render.image_settings
    settings.file_format = file_format
    if file_format == "OPEN_EXR":
        settings.color_depth = "32"
    else:
        settings.color_depth = "8"
        settings.color_mode = "RGB"
    bpy.data.images["Render Result"].save_render(filepath=path, scene=scene)


def render_array(scene, path):
    rgb, seconds = car_scene.render(scene, path)
    return rgb, seconds


def main():
    parser = argparse.ArgumentParser(description="the demo car under forest.exr")
    parser.add_argument("--out", default=os.path.join(car_scene.ROOT, "out"))
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(car_scene.script_arguments())
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    os.environ.setdefault("SUNLIT_BENCH_CACHE", os.path.join(out, "bench"))
    car_scene.enable_sunlit()
    from sunlit.sun import lighting

    width, height, samples = (320, 240, 32) if args.quick else (480, 360, 64)
    scene = car_scene.build("pictures", hdri=car_scene.bundled(HDRI), strength=1.0,
                            rotation_deg=car_scene.SIDE_LIGHT_ROTATION_DEG[HDRI],
                            interpolation="Linear", width=width, height=height)
    parts = {"tyre": [o for o in scene.objects if o.name.startswith("Wheel.")],
             "ground": [scene.objects["Ground"]]}
    written = demo_textures.apply(scene, parts, os.path.join(out, "textures"))
    print("demo: textures %s" % ", ".join(os.path.basename(p) for p in written))
    car_scene.set_sunlit(scene, samples, mode="COMPENSATE")
    scene.world.sunlit.compensation_ratio = "IES"
    scene.view_settings.view_transform = "Standard"  # not Filmic (3.4) / AgX (4.x+)
    scene.view_settings.look = "None"
    blend = os.path.join(out, "demo-car.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    print("demo: saved %s" % blend)

    started = time.perf_counter()
    exr = os.path.join(out, "demo-car.exr")
    rgb, seconds = render_array(scene, exr)
    scale = strip.grey_card_scale(rgb)
    scene.view_settings.exposure = math.log2(scale)
    png = os.path.join(out, "demo-car.png")
    save_render(scene, png, "PNG")
    print("demo: rendered %dx%d, %d samples, in %.1f s: %s, %s (PNG exposure %+.2f EV)"
          % (width, height, samples, seconds, png, exr, math.log2(scale)))

    summary = dict(lighting.world_lighting(scene.world).summary)
    summary["hdri"] = car_scene.bundled(HDRI)
    summary["blender"] = bpy.app.version_string
    report = os.path.join(out, "demo-car-sun.json")
    with open(report, "w") as f:
        json.dump(summary, f, indent=1, default=str)
    sun = [s for s in summary.get("sources", []) if s.get("is_sun")] or \
        summary.get("sources", [])[:1]
    print("demo: sun report %s: mode %s, scale %.4g, %d source(s)%s"
          % (report, summary.get("mode"), summary.get("scale", 1.0),
             len(summary.get("sources", [])),
             (", sun at elevation %.2f, azimuth %.2f deg" % (
                 sun[0].get("elevation_deg", float("nan")),
                 sun[0].get("azimuth_deg", float("nan")))) if sun else ""))

    # Before / after: extraction only, then the demo's own render.
    scene.view_settings.exposure = 0.0
    car_scene.set_sunlit(scene, samples, mode="OFF")
    before, _ = render_array(scene, os.path.join(out, "demo-car-off.exr"))
    panels, labels = [], []
    scales = [strip.grey_card_scale(before), scale]
    for image, text, s in ((before, "extracted only (OFF)", scales[0]),
                           (rgb, "compensated, sun x%.3g" % summary.get("scale", 1.0),
                            scales[1])):
        panels.append(strip.srgb8(image, s))
        labels.append("%s, light %+.1f EV" % (text, round(math.log2(scales[0] / s), 1) + 0.0))
    picture = strip.strip(panels, labels,
                          "Sunlit, %s.exr, %d spp, exposure per panel; Blender %s"
                          % (HDRI, samples, bpy.app.version_string))
    before_after = os.path.join(out, "demo-car-before-after.png")
    strip.write_png(before_after, picture)
    means = [float(np.mean(p @ strip.LUMA)) for p in (before, rgb)]
    print("demo: before/after %s: mean luminance %.4f (OFF) -> %.4f (COMPENSATE)"
          % (before_after, means[0], means[1]))
    path, shaded = composite(scene, out, samples, scale)
    print("demo: composite %s: the car's shadow darkens %.1f%% of the ground by a quarter or "
          "more; %.0f s in all" % (path, 100 * shaded, time.perf_counter() - started))


def render_passes(scene, path):
    """bpy.ops.render.render into a multilayer EXR at `path`; returns
    {pass name: H x W x C float64, top row first} of Combined and, when the
    view layer asks for it, Shadow Catcher."""
    settings = scene.render.image_settings
    compat.use_multilayer_exr(settings, True)
    settings.color_depth = "32"
    settings.exr_codec = "NONE"
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    compat.use_multilayer_exr(settings, False)  # what car_scene's settings expect next
    return exr_layers.passes(exr_layers.read_exr(path), scene.view_layers[0].name,
                             (("Combined", "RGBA"), ("Shadow Catcher", "RGB")))


def composite(scene, out, samples, exposure_scale):
    """demo-car-composite.png (the module's docstring); returns its path and
    the share of the ground the car's shadow darkens by a quarter or more."""
    ground = scene.objects["Ground"]
    settings = scene.sunlit
    # The backplate: the world alone, as the camera sees it (every object
    # unseen by the camera; one sample is exact for a background).
    hidden = [obj for obj in scene.objects if obj.type == "MESH"]
    for obj in hidden:
        obj.visible_camera = False
    car_scene.set_sunlit(scene, 1, mode="COMPENSATE")
    scene.world.sunlit.compensation_ratio = "IES"
    backplate = render_passes(scene, os.path.join(out, "demo-car-backplate.exr"))["Combined"]
    for obj in hidden:
        obj.visible_camera = True
    # The car on its catcher: the matte (Combined) and the ratio.
    ground.is_shadow_catcher = True
    scene.view_layers[0].sunlit.use_pass_shadow_catcher = True
    car_scene.set_sunlit(scene, samples, mode="COMPENSATE")
    scene.world.sunlit.compensation_ratio = "IES"
    scene.render.film_transparent = True
    passes = render_passes(scene, os.path.join(out, "demo-car-catcher.exr"))
    ground.is_shadow_catcher = False
    scene.view_layers[0].sunlit.use_pass_shadow_catcher = False
    scene.render.film_transparent = False
    matte, ratio = passes["Combined"], passes["Shadow Catcher"]
    # Alpha Over of the premultiplied matte onto backplate x ratio.
    shot = matte[..., :3] + backplate[..., :3] * ratio * (1.0 - matte[..., 3:4])
    panels = [strip.srgb8(backplate, exposure_scale),
              strip.srgb8(np.clip(ratio, 0.0, 1.0)),
              strip.srgb8(shot, exposure_scale)]
    picture = strip.strip(panels, ["backplate (%s.exr)" % HDRI, "Shadow Catcher pass",
                                   "backplate x pass, car over"],
                          "Sunlit, the ground a shadow catcher, Film Transparent, %d spp; "
                          "Blender %s" % (samples, bpy.app.version_string))
    path = os.path.join(out, "demo-car-composite.png")
    strip.write_png(path, picture)
    on_ground = matte[..., 3] == 0.0
    shaded = float(np.mean(ratio[on_ground].mean(axis=-1) < 0.75)) if on_ground.any() else 0.0
    return path, shaded


if __name__ == "__main__":
    try:
        main()
    except Exception:
        import traceback

        traceback.print_exc()
        sys.exit(1)
