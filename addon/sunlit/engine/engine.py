"""The Sunlit render engine: bl_idname 'SUNLIT', in the Render properties'
engine list (`scene.render.engine = 'SUNLIT'`, `blender -E SUNLIT`).

A thin loop, as BlendLuxCore's engine/final.py: render() hands the view
layer to session.render_frame with an EngineSink (Blender's render result,
progress and Esc); view_update()/view_draw() drive viewport.ViewportRender
and draw its pixels with the `gpu` module (bgl is gone in 5.0). Errors go
to the UI (self.report) and to the log; Blender keeps running.
"""

import sys
import traceback

import bpy

from .. import compat
from . import cryptomatte, reported, session, viewport

# Passes the engine writes (name, channels, channel ids, type): registered
# for the compositor (update_render_passes) and added to each result.
EXTRA_PASSES = (("Denoising Albedo", 3, "RGB", "COLOR"),
                ("Denoising Normal", 3, "XYZ", "VECTOR"))
# Passes a view layer asks for (view_layer.sunlit): its property, and the
# pass (name, channels, channel ids, type) as Cycles names it.
OPTIONAL_PASSES = (("use_pass_shadow_catcher", ("Shadow Catcher", 3, "RGB", "COLOR")),)


# With Render > Denoise on: the combined pass as rendered (Cycles' name).
NOISY_PASS = ("Noisy Image", 4, "RGBA", "COLOR")
# Blender's own data passes (ViewLayer flags, which Cycles and EEVEE read
# too), under the names and channel ids Cycles registers (their 5.0 names
# through compat.pass_name).
DATA_PASSES = (("use_pass_z", ("Depth", 1, "Z", "VALUE")),
               ("use_pass_object_index", ("IndexOB", 1, "X", "VALUE")),
               ("use_pass_material_index", ("IndexMA", 1, "X", "VALUE")),
               ("use_pass_mist", ("Mist", 1, "Z", "VALUE")),
               ("use_pass_uv", ("UV", 3, "UVA", "VECTOR")),
               ("use_pass_ambient_occlusion", ("AO", 3, "RGB", "COLOR")),
               ("use_pass_normal", ("Normal", 3, "XYZ", "VECTOR")))
def layer_passes(view_layer, scene=None):
    """EXTRA_PASSES and the optional ones `view_layer` asks for, and the
    noisy image when `scene` denoises."""
    settings = getattr(view_layer, "sunlit", None)
    wanted = [spec for prop, spec in OPTIONAL_PASSES if getattr(settings, prop, False)]
    wanted += [(compat.pass_name(spec[0]),) + spec[1:] for prop, spec in DATA_PASSES
               if getattr(view_layer, prop, False)]
    wanted += [(compat.pass_name(spec[0]),) + spec[1:]
               for _, spec, _ in session.light_passes_wanted(view_layer)]
    if scene is not None and getattr(getattr(scene, "sunlit", None), "use_denoising", False):
        wanted.append(NOISY_PASS)
    # View Layer > Passes > Cryptomatte: CryptoObject00 .. as Cycles names them.
    wanted += cryptomatte.pass_specs(view_layer)
    # View Layer > Light Groups: "Combined_<name>", RGB, as Cycles names them.
    wanted += [("Combined_%s" % name, 3, "RGB", "COLOR")
               for name in compat.light_group_indices(view_layer)]
    return EXTRA_PASSES + tuple(wanted)


class EngineSink:
    """session's sink over Blender's render result: one begin_result per
    view layer, update_result per pass, end_result at the end."""

    def __init__(self, engine, layer_name, quiet=False, said=None):
        self.engine = engine
        self.layer_name = layer_name
        self.result = None
        # Material previews render Blender's preview scene, whose own
        # materials (a checker floor) would warn on every thumbnail.
        self.quiet = quiet
        # The frame's reported.FrameWarnings: each text once per frame,
        # whatever the number of view layers (None: no bookkeeping).
        self.said = said

    def begin(self, frame):
        _, _, width, height = frame.rect
        # With a border, Blender's result is the border's rectangle and
        # (0, 0) is its corner; it places the rectangle in the full frame
        # itself unless use_crop_to_border.
        self.result = self.engine.begin_result(0, 0, width, height, layer=self.layer_name)

    def update(self, passes, final):
        layer = self.result.layers[0]
        for name, pixels in passes.items():
            render_pass = layer.passes.get(name) if hasattr(layer.passes, "get") else None
            if render_pass is None:
                render_pass = next((p for p in layer.passes if p.name == name), None)
            if render_pass is not None:
                compat.set_pass_pixels(render_pass, pixels)
        self.engine.update_result(self.result)

    def stamp(self, fields):
        """Metadata of the render ([(key, value)]: the Cryptomatte
        manifest), which Blender writes into the EXR's header. It goes on
        the engine's whole result (get_result, as Cycles' session stamps
        it): a begin_result part's own stamp data is not kept."""
        result = self.engine.get_result()
        for key, value in fields:
            result.stamp_data_add_field(key, value)

    def end(self, cancelled):
        if self.result is not None:
            # Keep what a cancelled render has: the last complete pass.
            self.engine.end_result(self.result)
            self.result = None

    def test_break(self):
        return self.engine.test_break()

    def progress(self, fraction, text):
        self.engine.update_progress(min(max(fraction, 0.0), 1.0))
        # In background mode the session prints the line itself; Blender
        # 3.4 would print update_stats' text a second time (5.0 does not).
        if not bpy.app.background:
            self.engine.update_stats("", text)

    def report(self, level, text):
        if self.quiet:
            return
        if self.said is not None and not self.said.first_time(text):
            return
        self.engine.report(level, text)
        if not bpy.app.background:
            # In background mode (blender -b, the bpy module) Blender prints
            # every report itself ("Warning: ..."; seen in 3.4 and 5.0); with
            # the UI a report goes to the status bar and the Info editor
            # only, so the terminal gets its line from here.
            print("Sunlit: warning: %s" % text, file=sys.stderr, flush=True)


class SunlitRenderEngine(bpy.types.RenderEngine):
    bl_idname = "SUNLIT"
    bl_label = "Sunlit"
    bl_use_preview = True           # material and world previews
    bl_use_eevee_viewport = True    # Material Preview shading uses EEVEE
    bl_use_shading_nodes_custom = False  # Blender's own shader nodes
    bl_use_postprocess = True       # the compositor and sequencer run after

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.viewport = None
        self.texture = None
        self.texture_key = None
        self.warnings_said = reported.FrameWarnings()

    def __del__(self):
        viewport_render = getattr(self, "viewport", None)
        if viewport_render is not None:
            viewport_render.free()

    # ---- final renders ----

    def render(self, depsgraph):
        layer_name = depsgraph.view_layer.name
        for name, channels, chan_id, _ in layer_passes(depsgraph.view_layer, depsgraph.scene):
            self.add_pass(name, channels, chan_id, layer=layer_name)
        overrides = None
        if self.is_preview:
            # Material previews: a quick look, not the scene's sample count,
            # and not denoised.
            overrides = {"samples": min(depsgraph.scene.sunlit.samples, 16),
                         "time_limit_s": 0.0, "use_denoising": False}
        said = None
        if not self.is_preview:
            scene = depsgraph.scene
            said = self.warnings_said
            said.begin_layer(scene.name, scene.frame_current, layer_name)
        sink = EngineSink(self, layer_name, quiet=self.is_preview, said=said)
        try:
            frame = session.render_frame(
                depsgraph, sink=sink, overrides=overrides,
                log=None if self.is_preview else (lambda text: print(text, flush=True)),
                print_lines=not self.is_preview)
            if frame.status == "cancelled":
                self.update_stats("", "Sunlit | cancelled")
        except session.RenderFailed as error:
            self.report({"ERROR"}, "Sunlit: %s" % error)
            if not bpy.app.background:  # Blender prints it itself there (above)
                session.log_error(error)
        except Exception as error:  # never take Blender down with us
            self.report({"ERROR"}, "Sunlit: %s: %s" % (type(error).__name__, error))
            # The traceback is no report: printed whatever the mode.
            session.log_error(traceback.format_exc())

    def update_render_passes(self, scene=None, renderlayer=None):
        self.register_pass(scene, renderlayer, "Combined", 4, "RGBA", "COLOR")
        for name, channels, chan_id, kind in layer_passes(renderlayer, scene):
            self.register_pass(scene, renderlayer, name, channels, chan_id, kind)

    # ---- the Rendered viewport ----

    def view_update(self, context, depsgraph):
        if self.viewport is None:
            self.viewport = viewport.ViewportRender()
        try:
            if self.viewport.update(depsgraph) == "unchanged":
                return
        except Exception as error:
            self.viewport.error = str(error)
            session.log_error(traceback.format_exc())
        if self.viewport.error:
            self.update_stats("", "Sunlit | %s" % self.viewport.error)
        self.tag_redraw()

    def view_draw(self, context, depsgraph):
        if self.viewport is None:
            self.view_update(context, depsgraph)
        region, view = context.region, context.region_data
        space = context.space_data
        camera = viewport.view_camera(view.view_matrix, view.window_matrix,
                                      view.is_perspective, space.clip_start, space.clip_end)
        self.viewport.view(camera, region.width, region.height, depsgraph.scene)
        shown = self.viewport.pixels()
        if shown is None:
            self.tag_redraw()
            return
        rgba, passes_done, running = shown
        self._draw(depsgraph.scene, rgba, region.width, region.height,
                   (self.viewport.generation, passes_done))
        self.update_stats("", "Sunlit | viewport | %d samples" % passes_done)
        if running:
            self.tag_redraw()

    def _draw(self, scene, rgba, width, height, key):
        import gpu
        from gpu_extras.presets import draw_texture_2d

        if key != self.texture_key:
            h, w = rgba.shape[:2]
            data = gpu.types.Buffer("FLOAT", w * h * 4, rgba.reshape(-1))
            self.texture = gpu.types.GPUTexture((w, h), format="RGBA16F", data=data)
            self.texture_key = key
        gpu.state.blend_set("ALPHA_PREMULT")
        self.bind_display_space_shader(scene)
        draw_texture_2d(self.texture, (0, 0), width, height)
        self.unbind_display_space_shader()
        gpu.state.blend_set("NONE")


def register():
    bpy.utils.register_class(SunlitRenderEngine)


def unregister():
    bpy.utils.unregister_class(SunlitRenderEngine)
