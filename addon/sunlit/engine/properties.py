"""scene.sunlit: the render settings of the Sunlit engine; view_layer.sunlit:
the passes a view layer asks for.

The names are fixed (issue 9): batch scripts and saved .blend files refer
to them. Each maps onto one field of the library's sunlit_render_params
(sunlit.h; docs/rendering.md, "Render") or of its device.
"""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty


class SunlitRenderSettings(bpy.types.PropertyGroup):
    # 128 samples: a clean-enough look at a sunny exterior at 1080p in a
    # minute on a laptop; the noise threshold stops converged pixels early.
    samples: IntProperty(
        name="Samples", default=128, min=1, max=1 << 20, soft_max=4096,
        description="Samples per pixel (the most, when a noise threshold is set)")
    max_bounces: IntProperty(
        name="Max Bounces", default=8, min=0, max=1024, soft_max=64,
        description="Scatterings after the first hit (0: direct light only)")
    threads: IntProperty(
        name="Threads", default=0, min=0, max=1024, soft_max=256,
        description="Render threads (0: one per processor core)")
    seed: IntProperty(
        name="Seed", default=0, min=0,
        description="Random seed: the same seed renders the same pixels, bit for bit")
    noise_threshold: FloatProperty(
        name="Noise Threshold", default=0.0, min=0.0, max=1.0, soft_max=0.1,
        precision=4, step=0.1,
        description="A pixel stops once its relative standard error is below this "
                    "(0: off, every pixel takes all samples)")
    time_limit_s: FloatProperty(
        name="Time Limit", default=0.0, min=0.0, soft_max=3600.0, unit="TIME_ABSOLUTE",
        description="Stop after this many seconds of rendering, at the end of a pass "
                    "(0: no limit)")
    # The identifiers and numbers are sunlit_sampler's (pinned, sunlit.h).
    sampler: EnumProperty(
        name="Sampler", default="SOBOL",
        items=(("INDEPENDENT", "Independent",
                "Independent random numbers per sample: the noise threshold's "
                "error estimate is exact for them", 0),
               ("SOBOL", "Sobol",
                "An Owen-scrambled Sobol sequence: less noise for the same samples; "
                "the noise threshold then stops pixels later than it needs to", 1)),
        description="Where the samples' random numbers come from")
    # Render properties > Sampling > Denoise, Cycles' settings and names
    # (scene.cycles.use_denoising, denoising_prefilter,
    # denoising_input_passes; their identifiers and numbers). Off by default,
    # where Cycles' is on: Sunlit's renders are compared with Cycles'
    # undenoised ones, and Debian's Blender has no OpenImageDenoise.
    use_denoising: BoolProperty(
        name="Denoise", default=False,
        description="Denoise the final render with Blender's OpenImageDenoise, guided by the "
                    "albedo and normal passes (the noisy image is kept as the Noisy Image pass)")
    denoising_prefilter: EnumProperty(
        name="Prefilter", default="ACCURATE",
        items=(("NONE", "None", "No prefiltering: use when the guiding passes are noise-free",
                1),
               ("FAST", "Fast", "Denoise the image and the guiding passes together", 2),
               ("ACCURATE", "Accurate",
                "Denoise the guiding passes first, then the image (slower, sharper)", 3)),
        description="How the guiding passes are cleaned before they guide the denoiser")
    denoising_input_passes: EnumProperty(
        name="Passes", default="RGB_ALBEDO_NORMAL",
        items=(("RGB", "None", "The image alone", 1),
               ("RGB_ALBEDO", "Albedo", "The image and the albedo pass", 2),
               ("RGB_ALBEDO_NORMAL", "Albedo and Normal",
                "The image, the albedo and the normal passes", 3)),
        description="The passes that guide the denoiser")
    # Render properties > Sampling > Denoise > Viewport (Cycles'
    # scene.cycles.use_preview_denoising and preview_denoising_start_sample).
    use_preview_denoising: BoolProperty(
        name="Viewport Denoise", default=False,
        description="Denoise the Rendered viewport with Blender's OpenImageDenoise, guided by "
                    "the albedo and normal passes, with the final render's Passes and "
                    "Prefilter")
    preview_denoising_start_sample: IntProperty(
        name="Start Sample", default=1, min=1, max=1 << 24,
        description="The viewport's samples before the denoiser starts")
    filter_width: FloatProperty(
        name="Filter Width", default=1.5, min=0.01, max=64.0, soft_max=10.0,
        subtype="PIXEL",
        description="Pixel filter width in pixels (Blackman-Harris, as Cycles; "
                    "0.01: no filtering)")


class SunlitViewLayerSettings(bpy.types.PropertyGroup):
    # Cycles' View Layer > Passes > Light > Shadow Catcher (view_layer.
    # cycles.use_pass_shadow_catcher), with its meaning: off, the combined
    # pass is the approximate shadow catcher; on, the matte and this pass.
    use_pass_shadow_catcher: BoolProperty(
        name="Shadow Catcher", default=False,
        description="Write the Shadow Catcher pass (the light the scene takes from or adds to "
                    "the catcher, per channel: multiply the backplate by it) and leave the "
                    "catcher transparent in Combined; off, Combined holds the catcher's shadow "
                    "as alpha (Cycles' approximate shadow catcher)")


def register():
    bpy.utils.register_class(SunlitRenderSettings)
    bpy.utils.register_class(SunlitViewLayerSettings)
    bpy.types.Scene.sunlit = PointerProperty(type=SunlitRenderSettings)
    bpy.types.ViewLayer.sunlit = PointerProperty(type=SunlitViewLayerSettings)


def unregister():
    del bpy.types.ViewLayer.sunlit
    del bpy.types.Scene.sunlit
    bpy.utils.unregister_class(SunlitViewLayerSettings)
    bpy.utils.unregister_class(SunlitRenderSettings)
