"""One render of one view layer: build the native scene (export.py), the
camera and the render parameters from scene.sunlit, start the library's
render, poll it, and hand each completed pass to a sink (Blender's render
result through the engine, or numpy arrays for scripts).

The library renders on its own threads and is polled (docs/rendering.md,
"The asynchronous protocol"): nothing calls back into Python, so the loop
here stays responsive; a cancel returns at once and abandons the pass
under way. BlendLuxCore's engine/final.py has the same shape.

Batch scripts (sunlit.batch) call render_frame(depsgraph, overrides=...)
with the settings they override; the engine calls it with an EngineSink.
"""

import sys
import threading
import time

import bpy
import numpy as np

from .. import compat, native, world_hdri
from . import cryptomatte, denoise, export

from ..materials.export import MaterialCache, MaterialError
from ..sun.lighting import world_lighting

# scene.sunlit's fields (properties.py) and their render_params names.
SETTINGS = {"samples": "samples", "max_bounces": "max_bounces", "seed": "seed",
            "noise_threshold": "noise_threshold", "time_limit_s": "time_limit_s",
            "filter_width": "filter_width_px", "sampler": "sampler"}
POLL_S = 0.05          # how often the loop looks at the render: Esc reacts in 50 ms
PASSES_WANTED = 16     # about this many image updates (and log lines) per render


class RenderFailed(RuntimeError):
    """The frame could not be rendered; the message says why (object, file)."""


def material_cache():
    return MaterialCache()


# ---- the device, kept across renders ----
# One native.Device (its thread pool and Embree device) serves every render
# of the session; it is remade only when scene.sunlit.threads changes.
_device_lock = threading.Lock()
_device = {"threads": None, "device": None}


def device(threads=0):
    with _device_lock:
        if _device["device"] is None or _device["threads"] != threads:
            _device["device"] = None  # the old one goes when its scenes do
            _device["device"] = native.Device(thread_count=threads)
            _device["threads"] = threads
        return _device["device"]


def release_device():
    with _device_lock:
        _device["device"] = None
        _device["threads"] = None


# ---- settings ----


def settings(scene, overrides=None):
    """scene.sunlit as a dict, `overrides` (same names) on top."""
    values = {name: getattr(scene.sunlit, name) for name in
              ("samples", "max_bounces", "threads", "seed", "noise_threshold",
               "time_limit_s", "filter_width", "sampler", "use_denoising",
               "denoising_prefilter", "denoising_input_passes", "use_preview_denoising",
               "preview_denoising_start_sample")}
    for name, value in (overrides or {}).items():
        if name not in values:
            raise ValueError("unknown Sunlit setting %r (expected one of %s)"
                             % (name, ", ".join(sorted(values))))
        values[name] = value
    return values


# Blender's own light passes (ViewLayer flags), Cycles' names and channel
# ids (their 5.0 names through compat.pass_name), and the library's pass
# each reads (native.PASSES).
LIGHT_PASSES = (("use_pass_diffuse_direct", ("DiffDir", 3, "RGB", "COLOR"), "diffuse_direct"),
                ("use_pass_diffuse_indirect", ("DiffInd", 3, "RGB", "COLOR"),
                 "diffuse_indirect"),
                ("use_pass_diffuse_color", ("DiffCol", 3, "RGB", "COLOR"), "diffuse_color"),
                ("use_pass_glossy_direct", ("GlossDir", 3, "RGB", "COLOR"), "glossy_direct"),
                ("use_pass_glossy_indirect", ("GlossInd", 3, "RGB", "COLOR"),
                 "glossy_indirect"),
                ("use_pass_glossy_color", ("GlossCol", 3, "RGB", "COLOR"), "glossy_color"),
                ("use_pass_transmission_direct", ("TransDir", 3, "RGB", "COLOR"),
                 "transmission_direct"),
                ("use_pass_transmission_indirect", ("TransInd", 3, "RGB", "COLOR"),
                 "transmission_indirect"),
                ("use_pass_transmission_color", ("TransCol", 3, "RGB", "COLOR"),
                 "transmission_color"),
                ("use_pass_emit", ("Emit", 3, "RGB", "COLOR"), "emission"),
                ("use_pass_environment", ("Env", 3, "RGB", "COLOR"), "environment"))


def light_passes_wanted(view_layer):
    """The LIGHT_PASSES entries `view_layer` asks for."""
    return [entry for entry in LIGHT_PASSES if getattr(view_layer, entry[0], False)]


# Blender's World > Mist Pass > Falloff as the exponent Cycles raises the
# mist to (kernel/film/data_passes.h).
MIST_EXPONENTS = {"QUADRATIC": 2.0, "LINEAR": 1.0, "INVERSE_QUADRATIC": 0.5}


def mist_params(scene, view_layer):
    """The render params of the Mist pass: off unless the view layer asks
    for it; then World > Mist Pass's start, depth and falloff (Blender's
    defaults without a world)."""
    if not getattr(view_layer, "use_pass_mist", False):
        return {"mist": 0}
    settings = getattr(scene.world, "mist_settings", None) if scene.world else None
    return {"mist": 1,
            "mist_start": max(float(getattr(settings, "start", 5.0)), 0.0),
            "mist_depth": max(float(getattr(settings, "depth", 25.0)), 1e-6),
            "mist_exponent": MIST_EXPONENTS.get(getattr(settings, "falloff", "QUADRATIC"), 2.0)}


def film_settings(scene):
    """(Film > Transparent, Transparent Glass, its roughness threshold
    clamped to the library's 0 .. 1) of `scene`: the final render's and the
    viewport's."""
    glass, roughness = compat.transparent_glass(scene)
    return (bool(scene.render.film_transparent), glass, min(max(roughness, 0.0), 1.0))


def light_path_params(scene):
    """The render params of Cycles' Light Paths > Clamping and Caustics
    (compat.light_path_settings) and of its Sampling > Lights > Light Tree
    (compat.light_tree): the final render's and the viewport's. Cycles'
    values, negative ones as 0 (off), as its UI's soft minimum."""
    s = compat.light_path_settings(scene)
    return {"clamp_direct": max(s["sample_clamp_direct"], 0.0),
            "clamp_indirect": max(s["sample_clamp_indirect"], 0.0),
            "filter_glossy": max(s["blur_glossy"], 0.0),
            "caustics_reflective": int(s["caustics_reflective"]),
            "caustics_refractive": int(s["caustics_refractive"]),
            "light_tree": int(compat.light_tree(scene))}


def ao_params(scene, view_layer):
    """The render params of the Ambient Occlusion pass: off unless the view
    layer asks for it; then World > Ambient Occlusion > Distance (Blender's
    default 10 without a world)."""
    if not getattr(view_layer, "use_pass_ambient_occlusion", False):
        return {"ao_pass": 0}
    light = getattr(scene.world, "light_settings", None) if scene.world else None
    return {"ao_pass": 1, "ao_distance": max(float(getattr(light, "distance", 10.0)), 1e-6)}


def data_passes_wanted(view_layer):
    """Whether the view layer asks for a pass the library's data passes
    make (Blender's ViewLayer.use_pass_z, _object_index, _material_index)."""
    return any(getattr(view_layer, flag, False)
               for flag in ("use_pass_z", "use_pass_object_index", "use_pass_material_index"))


def sampler_name(value):
    """scene.sunlit.sampler ('INDEPENDENT', 'SOBOL', any case) as
    native.render_params takes it."""
    name = str(value).lower()
    if name not in native.SAMPLERS:
        raise ValueError("unknown Sunlit sampler %r (expected one of %s)"
                         % (value, ", ".join(n.upper() for n in native.SAMPLERS)))
    return name


def samples_per_pass(samples, time_limit_s):
    """Samples each pixel gets per pass: about PASSES_WANTED passes, at most
    16 samples each; 1 under a time limit, which stops at a pass's end."""
    if time_limit_s > 0:
        return 1
    return max(1, min(16, samples // PASSES_WANTED))


# ---- sinks: where the passes go ----


class ArraySink:
    """Keeps the last passes as numpy arrays (bottom row first, Blender's
    order): for scripts and tests. `cancel_after` passes (None: never)
    simulates Esc."""

    def __init__(self, cancel_after=None):
        self.passes = {}
        self.updates = 0
        self.cancel_after = cancel_after
        self.messages = []
        self.lines = []

    def begin(self, frame):
        self.frame = frame

    def update(self, passes, final):
        self.passes = {name: array.copy() for name, array in passes.items()}
        self.updates += 1

    def end(self, cancelled):
        self.cancelled = cancelled

    def test_break(self):
        return self.cancel_after is not None and self.updates >= self.cancel_after

    def progress(self, fraction, text):
        self.lines.append(text)

    def report(self, level, text):
        self.messages.append((level, text))


# ---- one frame ----


class FrameRender:
    """Everything one render of one view layer needs, built by prepare():
    the native scene, camera and render parameters."""

    def __init__(self, depsgraph, overrides=None, border="scene", log=None):
        self.depsgraph = depsgraph
        self.scene = depsgraph.scene
        self.values = settings(self.scene, overrides)
        self.border_mode = border
        self.log = log or (lambda text: None)
        self.warnings = []
        self.export_stats = None
        self.final_stats = None
        self.native_scene = None
        self.render = None

    def _warn(self, text):
        if text not in self.warnings:
            self.warnings.append(text)

    def _environment(self):
        world = self.scene.world

        def info(levels, text):
            # Warnings come back in lighting.warnings and are reported
            # once with the export's; the analysis' INFO line is logged.
            if "INFO" in levels:
                self.log(text)

        try:
            lighting = world_lighting(world, report=info)
        except (world_hdri.WorldHdriError, native.SunlitError) as error:
            raise RenderFailed("world '%s': %s" % (world.name if world else "-", error)) \
                from error
        for text in lighting.warnings:
            self._warn(text)
        return lighting.environment

    def prepare(self):
        scene = self.scene
        camera = scene.camera
        if camera is None:
            raise RenderFailed("scene '%s' has no camera" % scene.name)
        width, height = export.render_size(scene.render)
        if abs(scene.render.pixel_aspect_x - scene.render.pixel_aspect_y) > 1e-6:
            self._warn("pixel aspect %.3g:%.3g is not supported: square pixels rendered"
                       % (scene.render.pixel_aspect_x, scene.render.pixel_aspect_y))
        if scene.render.use_motion_blur:
            self._warn("motion blur is not supported: objects are rendered where they are at "
                       "the current frame")
        border = export.border_rect(scene.render, width, height) \
            if self.border_mode == "scene" else self.border_mode
        self.full_size = (width, height)
        self.rect = border or (0, 0, width, height)
        try:
            # The camera first: a panoramic one is refused before any export.
            cam = export.camera_params(camera.evaluated_get(self.depsgraph), self.depsgraph)
            start = time.perf_counter()
            self.native_scene = native.Scene(device(int(self.values["threads"])))
            materials = material_cache()
            self.export_stats = export.export_scene(self.depsgraph, self.native_scene,
                                                    materials)
            self.material_pass_indices = dict(materials.pass_indices)
            self.material_names = dict(materials.names)
            for text in self.export_stats.warnings + list(getattr(materials, "warnings", [])):
                self._warn(text)
            environment = self._environment()
            if environment is not None:
                self.native_scene.set_environment(environment)
            self.light_groups = self.export_stats.light_groups
            self._set_world_light_groups()
            self.native_scene.commit()
            self.export_stats.instanced_triangles = \
                self.native_scene.info["instanced_triangle_count"]
            self.build_seconds = time.perf_counter() - start
            samples = int(self.values["samples"])
            film = film_settings(self.scene)
            params = dict(width=width, height=height, samples=samples,
                          max_bounces=int(self.values["max_bounces"]),
                          seed=int(self.values["seed"]),
                          noise_threshold=float(self.values["noise_threshold"]),
                          time_limit_s=float(self.values["time_limit_s"]),
                          filter_width_px=float(self.values["filter_width"]),
                          sampler=sampler_name(self.values["sampler"]),
                          samples_per_pass=samples_per_pass(
                              samples, float(self.values["time_limit_s"])),
                          # Film > Transparent: no background in colour;
                          # alpha is the share of camera rays that hit.
                          # and Transparent Glass (Cycles' settings, read where
                          # the Cycles add-on keeps them).
                          film_transparent=int(film[0]), transparent_glass=int(film[1]),
                          transparent_glass_roughness=film[2],
                          # Light Paths > Clamping, Caustics (Cycles' settings).
                          **light_path_params(self.scene),
                          # View Layer > Passes > Shadow Catcher: the matte
                          # and the ratio apart, else the approximate one.
                          shadow_catcher_pass=int(self.shadow_catcher_pass),
                          # View Layer > Passes > Data: Z, Object Index,
                          # Material Index (Blender's own ViewLayer flags).
                          data_passes=int(bool(data_passes_wanted(self.depsgraph.view_layer))),
                          # View Layer > Light Groups: a pass each.
                          light_groups=len(self.light_groups),
                          # View Layer > Passes > Light: Diffuse, Glossy,
                          # Transmission, Emission, Environment.
                          light_passes=int(bool(light_passes_wanted(self.depsgraph.view_layer))),
                          # View Layer > Passes > Cryptomatte: its Levels
                          # of coverage, kept when a type is asked for.
                          cryptomatte_ranks=(cryptomatte.levels(self.depsgraph.view_layer)
                                             if self.cryptomatte else 0),
                          # View Layer > Passes > Data > Normal (the first surface's).
                          normal_pass=int(bool(getattr(self.depsgraph.view_layer,
                                                       "use_pass_normal", False))),
                          # View Layer > Passes > Data > UV (the render UV map).
                          uv_pass=int(bool(getattr(self.depsgraph.view_layer, "use_pass_uv",
                                                   False))),
                          # View Layer > Passes > Light > Ambient Occlusion, over
                          # World > Ambient Occlusion > Distance.
                          **ao_params(self.scene, self.depsgraph.view_layer),
                          # View Layer > Passes > Data > Mist, by World > Mist Pass.
                          **mist_params(self.scene, self.depsgraph.view_layer))
            if border:
                params.update(border_x=border[0], border_y=border[1],
                              border_width=border[2], border_height=border[3])
            self.params = params
            self.render = native.Render(self.native_scene, cam, **params)
        except native.SunlitError as error:
            raise RenderFailed(str(error)) from error
        except (export.ExportError, MaterialError) as error:
            raise RenderFailed(str(error)) from error
        return self

    @property
    def cryptomatte(self):
        """Whether the view layer asks for a Cryptomatte type."""
        return bool(cryptomatte.wanted(self.depsgraph.view_layer))

    @property
    def shadow_catcher_pass(self):
        """Whether the view layer asks for the Shadow Catcher pass."""
        settings = getattr(self.depsgraph.view_layer, "sunlit", None)
        return bool(getattr(settings, "use_pass_shadow_catcher", False))

    def passes(self, final=False):
        """The last complete pass: combined (RGBA), albedo, normal, and the
        Shadow Catcher, data, light group and light passes the view layer
        asks for, each H x W x C float32, bottom
        row first (Blender's order). final: the render's last, denoised when
        Denoise is on (the noisy combined kept as Noisy Image)."""
        # Its alpha is the library's, as Cycles': on an opaque film 1 but
        # where holdouts are, and the catcher's ground in the matte.
        combined = self.render.read_pass("combined", flip=True)
        passes = {"Combined": combined,
                  "Denoising Albedo": self.render.read_pass("albedo", flip=True),
                  "Denoising Normal": self.render.read_pass("normal", flip=True)}
        if self.shadow_catcher_pass:
            passes["Shadow Catcher"] = self.render.read_pass("shadow_catcher", flip=True)
        passes.update(self._data_passes())
        passes.update(self.light_group_passes())
        for _, spec, library_pass in light_passes_wanted(self.depsgraph.view_layer):
            passes[compat.pass_name(spec[0])] = self.render.read_pass(library_pass, flip=True)
        if final and self.cryptomatte:
            # The coverage of every sample, once the render has ended; its
            # manifest goes into the result's metadata (run: sink.stamp).
            crypto, self.stamp_fields = cryptomatte.layer_passes(
                self.render, self.depsgraph.view_layer, self.export_stats.instance_names,
                self.material_names)
            passes.update(crypto)
        if self.values["use_denoising"]:
            passes["Noisy Image"] = combined
            if final:
                passes["Combined"] = self._denoised(passes)
        return passes

    def _set_world_light_groups(self):
        """The world's map in its Light Group, the extracted sun in its own
        (world.sunlit.sun_lightgroup) or the world's; a group name the view
        layer lacks is warned about once and left out."""
        world = self.scene.world
        if world is None or not self.light_groups:
            return
        map_group = compat.light_group_of(world, self.light_groups)
        sun_name = getattr(getattr(world, "sunlit", None), "sun_lightgroup", "") or ""
        sun_group = self.light_groups.get(sun_name, -1) if sun_name else map_group
        if sun_name and sun_group < 0:
            self._warn("world '%s': its sun's light group '%s' is not one of the view layer's "
                       "light groups: the sun is in the Combined pass only"
                       % (world.name, sun_name))
        self.native_scene.set_environment_light_groups(map_group, sun_group)

    def light_group_passes(self):
        """{"Combined_<group>": H x W x 3} of the view layer's Light Groups."""
        return {"Combined_%s" % name: self.render.read_light_group(index, flip=True)
                for name, index in self.light_groups.items()}

    def _data_passes(self):
        """Depth, IndexOB and IndexMA as the view layer asks (H x W x 1):
        the library's first-sample depth as it is (1e10 where nothing is
        hit, as Cycles), its instance and material ids mapped to the Blender
        objects' and materials' pass indices (0 where nothing is hit)."""
        layer = self.depsgraph.view_layer
        out = {}
        if getattr(layer, "use_pass_mist", False):
            out["Mist"] = self.render.read_pass("mist", flip=True)
        if getattr(layer, "use_pass_uv", False):
            out["UV"] = self.render.read_pass("uv", flip=True)
        if getattr(layer, "use_pass_normal", False):
            out["Normal"] = self.render.read_pass("surface_normal", flip=True)
        if getattr(layer, "use_pass_ambient_occlusion", False):
            out[compat.pass_name("AO")] = self.render.read_pass("ao", flip=True)
        if not data_passes_wanted(layer):
            return out
        if getattr(layer, "use_pass_z", False):
            out["Depth"] = self.render.read_pass("depth", flip=True)
        for flag, name, library_pass, table in (
                ("use_pass_object_index", "IndexOB", "instance_id",
                 self.export_stats.pass_indices),
                ("use_pass_material_index", "IndexMA", "material_index",
                 self.material_pass_indices)):
            if not getattr(layer, flag, False):
                continue
            ids = self.render.read_pass(library_pass, flip=True)
            lookup = np.zeros(max(table.keys(), default=-1) + 2, np.float32)
            for key, value in table.items():
                lookup[key + 1] = value  # -1 (nothing) reads slot 0: 0
            index = np.clip(ids.astype(np.int64) + 1, 0, len(lookup) - 1)
            out[compat.pass_name(name)] = lookup[index]
        return out

    def _denoised(self, passes):
        """Combined through OpenImageDenoise (denoise.py), timed into
        self.denoise_seconds; the noisy one, with a warning once, when the
        build has none or it fails."""
        ok, why = denoise.available()
        if not ok:
            self._warn("denoising: %s: the image is not denoised" % why)
            return passes["Combined"]
        start = time.perf_counter()
        try:
            out = denoise.denoise(passes["Combined"], passes["Denoising Albedo"],
                                  passes["Denoising Normal"],
                                  prefilter=self.values["denoising_prefilter"],
                                  input_passes=self.values["denoising_input_passes"],
                                  threads=int(self.values["threads"]))
        except denoise.DenoiseError as error:
            self._warn("denoising: %s: the image is not denoised" % error)
            return passes["Combined"]
        self.denoise_seconds = time.perf_counter() - start
        self.log("Sunlit | denoised in %.2f s (OpenImageDenoise, prefilter %s, %s)"
                 % (self.denoise_seconds, self.values["denoising_prefilter"].lower(),
                    self.values["denoising_input_passes"].lower()))
        return out

    def progress_line(self, progress):
        total = -(-self.params["samples"] // self.params["samples_per_pass"])
        error = progress["relative_error_mean"]
        return ("Sunlit | frame %d | pass %d/%d | %d samples | %.1f s | rel. error %s"
                % (self.scene.frame_current, progress["passes_done"], total,
                   progress["samples_done"], progress["elapsed_s"],
                   "%.3f" % error if error >= 0 else "-"))

    def run(self, sink, print_lines=None):
        """Start, poll, hand passes to `sink`; returns "finished" or
        "cancelled". Raises RenderFailed for a failed render."""
        if print_lines is None:
            print_lines = bpy.app.background
        sink.begin(self)
        self.render.start()
        shown = 0
        cancelled = False
        try:
            while True:
                if sink.test_break():
                    self.render.cancel()
                    cancelled = True
                    break
                progress = self.render.progress
                if progress["passes_done"] > shown:
                    shown = progress["passes_done"]
                    line = self.progress_line(progress)
                    sink.update(self.passes(), final=False)
                    sink.progress(progress["fraction_done"], line)
                    if print_lines:
                        print(line, flush=True)
                if progress["state"] != "running":
                    break
                time.sleep(POLL_S)
            status = self.render.wait()
        except native.SunlitError as error:
            sink.end(cancelled=True)
            raise RenderFailed(str(error)) from error
        cancelled = cancelled or status == "cancelled"
        progress = self.render.progress
        if progress["passes_done"] > shown or shown == 0 or (
                (self.values["use_denoising"] or self.cryptomatte) and not cancelled):
            said = len(self.warnings)
            self.stamp_fields = []
            sink.update(self.passes(final=not cancelled), final=True)
            if self.stamp_fields and hasattr(sink, "stamp"):
                sink.stamp(self.stamp_fields)
            for text in self.warnings[said:]:  # the denoiser's, if any
                sink.report({"WARNING"}, text)
        if progress["passes_done"] > shown:
            line = self.progress_line(progress)
            sink.progress(progress["fraction_done"], line)
            if print_lines:
                print(line, flush=True)
        self.final_stats = self.render.stats
        text = dropped_light_warning(self.final_stats["dropped_contributions"])
        if text:
            self.warnings.append(text)
            sink.report({"WARNING"}, text)
        sink.end(cancelled)
        self.status = "cancelled" if cancelled else "finished"
        self.final_progress = progress
        return self.status

    def close(self):
        """Free the render and the scene (the device stays for the next)."""
        if self.render is not None:
            self.render.close()
            self.render = None
        if self.native_scene is not None:
            self.native_scene.close()
            self.native_scene = None


def dropped_light_warning(count):
    """The warning for a render whose integrator left out `count` light
    terms too bright for its float (sunlit_render_stats'
    dropped_contributions), or None for 0."""
    if count <= 0:
        return None
    return ("%d light term%s too bright for the renderer's float (past 3.4e38) and left out: "
            "those paths render black, not saturated; lower the lamps' power or the "
            "world's strength" % (count, " was" if count == 1 else "s were"))


def render_frame(depsgraph, sink=None, overrides=None, border="scene", log=None,
                 print_lines=None):
    """Render the depsgraph's view layer with scene.sunlit (and `overrides`:
    samples, max_bounces, threads, seed, noise_threshold, time_limit_s,
    filter_width, sampler, use_denoising, denoising_prefilter,
    denoising_input_passes) into `sink` (an ArraySink when None). `border`: "scene"
    (the scene's border settings), None (the whole image) or (x, y, w, h)
    in pixels, top-left origin. print_lines: one progress line per pass on
    stdout (None: in background mode). Returns the FrameRender (closed) with
    .status, .warnings, .export_stats, .final_progress; raises
    RenderFailed with a message naming what failed."""
    sink = sink if sink is not None else ArraySink()
    frame = FrameRender(depsgraph, overrides, border, log)
    try:
        frame.prepare()
        for text in frame.warnings:
            sink.report({"WARNING"}, text)
        frame.run(sink, print_lines=print_lines)
    finally:
        frame.close()
    frame.sink = sink
    return frame


def log_error(text):
    print("Sunlit: error: %s" % text, file=sys.stderr, flush=True)

