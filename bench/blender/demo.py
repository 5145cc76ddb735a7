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
import car_scene  # noqa: E402
import demo_textures  # noqa: E402
import strip  # noqa: E402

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
    print("demo: before/after %s: mean luminance %.4f (OFF) -> %.4f (COMPENSATE); "
          "%.0f s in all" % (before_after, means[0], means[1], time.perf_counter() - started))


if __name__ == "__main__":
    try:
        main()
    except Exception:
        import traceback

        traceback.print_exc()
        sys.exit(1)
