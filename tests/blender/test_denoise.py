"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or ~/.cache/sunlit/bpy-5.0.1/bin/python this, Blender 5.0 as a module).

Render properties > Denoise (scene.sunlit.use_denoising, engine/denoise.py:
Blender's own OpenImageDenoise through ctypes, guided by the Denoising
Albedo and Normal passes). On engine_testing's scene (a ground, cubes,
spheres, four lamps and a uniform world) at 4 samples against a 512-sample
reference of the same seed family (4, not 8: with the light tree 8 samples
are 2.6x less noisy in RMSE than they were, 0.055 against 0.143, and what
is left is near what the denoiser leaves, so the 2x criterion would
measure the input's noise rather than the denoiser):

Where the Blender build has OpenImageDenoise (the bpy module's):
- the denoised Combined is closer to the reference than the noisy one by
  a factor of 2 or more in RMSE, with each prefilter (None, Fast,
  Accurate) and with the image alone as input; its mean within 2 % of the
  reference's; every value finite and >= 0; alpha untouched;
- the Noisy Image pass is, bit for bit, the render with Denoise off;
- through bpy.ops.render.render, the multilayer EXR holds Combined
  (denoised) and Noisy Image.
- Render properties > Denoise > Viewport: the Rendered viewport's image
  (viewport.ViewportRender, at the final size) at 4 samples is 2x or more
  closer to the reference with it on.
Where it has none (Debian's 3.4.1): the render reports once that it is not
denoised, naming why, and Combined is the noisy image, bit for bit; the
viewport's image is as it is, with one warning.
"""

import os
import sys
import tempfile
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import engine_testing as et  # noqa: E402
from engine_testing import sunlit  # noqa: E402
from sunlit.engine import denoise, session, viewport  # noqa: E402

NOISY_SAMPLES = 4
REFERENCE_SAMPLES = 512


def render(**overrides):
    """(passes dict, FrameRender) of scene.sunlit with `overrides`."""
    frame = session.render_frame(bpy.context.evaluated_depsgraph_get(), overrides=overrides)
    return frame.sink.passes, frame


def rmse(image, reference):
    return float(np.sqrt(np.mean((image[..., :3] - reference[..., :3]) ** 2)))


def viewport_image(scene, denoised, passes=NOISY_SAMPLES):
    """(the Rendered viewport's image of the scene camera after `passes`
    passes, its warnings) with Viewport Denoise on or off; the region twice
    the final size, so that the viewport renders at it."""
    scene.sunlit.use_preview_denoising = denoised
    depsgraph = bpy.context.evaluated_depsgraph_get()
    region = (2 * scene.render.resolution_x, 2 * scene.render.resolution_y)
    camera = scene.camera
    window = camera.calc_matrix_camera(depsgraph, x=region[0], y=region[1])
    params = viewport.view_camera(camera.matrix_world.inverted(), window, True,
                                  camera.data.clip_start, camera.data.clip_end)
    view = viewport.ViewportRender()
    view.sync(depsgraph)
    view.view(params, *region, scene)
    shown = None
    for _ in range(2000):
        shown = view.pixels()
        if shown is not None and (shown[1] >= passes or not shown[2]):
            break
        time.sleep(0.01)
    warnings = list(view.warnings)
    view.free()
    scene.sunlit.use_preview_denoising = False
    return (shown[0] if shown is not None else None), warnings


def check_viewport(checks, scene, reference, ok):
    """Render properties > Denoise > Viewport: the viewport's image at 8
    samples denoised (closer to the reference by 2x or more), or, without
    OpenImageDenoise, as it is with one warning."""
    noisy, _ = viewport_image(scene, False)
    denoised, warnings = viewport_image(scene, True)
    if noisy is None or denoised is None:
        checks.check("viewport denoising: the viewport renders", False)
        return
    if not ok:
        checks.check("viewport denoising without OpenImageDenoise: the image as it is, one "
                     "warning", np.array_equal(noisy, denoised) and
                     sum("viewport" in t and "not denoised" in t for t in warnings) == 1,
                     "; ".join(warnings))
        return
    base, error = rmse(noisy, reference["Combined"]), rmse(denoised, reference["Combined"])
    print("denoise: viewport: RMSE %.4f against the noisy viewport's %.4f (%.2fx)"
          % (error, base, base / error))
    checks.check("viewport denoising: the viewport's image 2x closer to the reference or more",
                 base / error >= 2.0 and bool(np.all(np.isfinite(denoised))),
                 "%.2fx" % (base / error))


def main(checks):
    sunlit.register()
    try:
        scene = et.build_scene(width=96, height=72, samples=NOISY_SAMPLES, seed=5)
        reference, _ = render(samples=REFERENCE_SAMPLES, seed=11, use_denoising=False)
        noisy, _ = render(use_denoising=False)
        ok, why = denoise.available()
        print("denoise: OpenImageDenoise %s" % (why if not ok else "at %s" % why))
        check_viewport(checks, scene, reference, ok)
        if not ok:
            passes, frame = render(use_denoising=True)
            said = [t for t in frame.sink.messages if "denois" in t[1]]
            checks.check("without OpenImageDenoise: one warning says the image is not denoised",
                         len(said) == 1 and "not denoised" in said[0][1],
                         "; ".join(t[1] for t in said))
            checks.check("without OpenImageDenoise: Combined is the noisy image, bit for bit",
                         np.array_equal(passes["Combined"], noisy["Combined"]))
            return
        base = rmse(noisy["Combined"], reference["Combined"])
        for prefilter, inputs in (("ACCURATE", "RGB_ALBEDO_NORMAL"),
                                  ("FAST", "RGB_ALBEDO_NORMAL"),
                                  ("NONE", "RGB_ALBEDO_NORMAL"),
                                  ("ACCURATE", "RGB")):
            passes, frame = render(use_denoising=True, denoising_prefilter=prefilter,
                                   denoising_input_passes=inputs)
            combined = passes["Combined"]
            error = rmse(combined, reference["Combined"])
            mean = float(combined[..., :3].mean()) / float(reference["Combined"][..., :3].mean())
            what = "%s, %s" % (prefilter.lower(), inputs.lower())
            print("denoise: %s: RMSE %.4f against the noisy image's %.4f (%.2fx), mean ratio "
                  "%.4f, %.2f s" % (what, error, base, base / error, mean,
                                    getattr(frame, "denoise_seconds", float("nan"))))
            checks.check("%s: RMSE against the reference halved or better" % what,
                         error * 2.0 <= base, "%.4f against %.4f" % (error, base))
            checks.check("%s: the mean within 2%% of the reference's" % what,
                         abs(mean - 1.0) <= 0.02, "ratio %.4f" % mean)
            checks.check("%s: finite and >= 0, alpha untouched" % what,
                         bool(np.isfinite(combined).all() and (combined >= 0).all()
                              and np.array_equal(combined[..., 3], noisy["Combined"][..., 3])))
            checks.check("%s: the Noisy Image pass is the render without Denoise, bit for bit"
                         % what, np.array_equal(passes["Noisy Image"], noisy["Combined"]))
        scene.sunlit.use_denoising = True
        with tempfile.TemporaryDirectory() as folder:
            channels = et.read_exr(et.render_to_exr(scene, folder, "denoised", multilayer=True))
        layer = scene.view_layers[0].name
        present = all("%s.%s.%s" % (layer, name, c) in channels
                      for name in ("Combined", "Noisy Image") for c in "RGBA")
        checks.check("bpy.ops.render.render: Combined and Noisy Image in the multilayer EXR",
                     present)
        if present:
            noisy_file = channels["%s.Noisy Image.R" % layer]
            combined_file = channels["%s.Combined.R" % layer]
            checks.check("bpy.ops.render.render: the file's Combined is denoised (differs from "
                         "its Noisy Image)", not np.array_equal(noisy_file, combined_file))
        scene.sunlit.use_denoising = False
    finally:
        sunlit.unregister()


if __name__ == "__main__":
    et.run("denoise", main)
