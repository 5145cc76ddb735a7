"""The Render properties of the Sunlit engine (scene.sunlit), and Blender's
generic panels (Dimensions, Output, Format, Frame Range, Color Management,
Metadata, camera and lamp data, materials and world surface) told to show
for it. No other module imports this one."""

import bpy

from . import denoise

ENGINE = "SUNLIT"

# Blender's own panels that list 'BLENDER_RENDER' in COMPAT_ENGINES are the
# engine-independent ones (the render-engine template's rule); the EEVEE
# panels below also describe data Sunlit reads (lamp power and shape, the
# node surfaces). Names missing in a version are skipped.
# Freestyle strokes are not drawn by Sunlit: its panel stays hidden.
EXCLUDED = {"VIEWLAYER_PT_filter", "VIEWLAYER_PT_layer_passes", "RENDER_PT_freestyle"}
EXTRA = ("DATA_PT_EEVEE_light", "DATA_PT_spot",
         "DATA_PT_area", "EEVEE_WORLD_PT_surface", "EEVEE_MATERIAL_PT_context_material",
         "EEVEE_MATERIAL_PT_surface", "EEVEE_MATERIAL_PT_settings")


def _generic_panels():
    found = []
    for panel in bpy.types.Panel.__subclasses__():
        engines = getattr(panel, "COMPAT_ENGINES", None)
        if engines is None or panel.__name__ in EXCLUDED:
            continue
        if "BLENDER_RENDER" in engines or panel.__name__ in EXTRA:
            found.append(panel)
    return found


class SunlitRenderPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "render"
    COMPAT_ENGINES = {ENGINE}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


class RENDER_PT_sunlit_sampling(SunlitRenderPanel, bpy.types.Panel):
    bl_label = "Sampling"

    def draw(self, context):
        settings = context.scene.sunlit
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        column = layout.column(align=True)
        column.prop(settings, "samples")
        column.prop(settings, "noise_threshold")
        column.prop(settings, "time_limit_s")
        layout.prop(settings, "sampler")
        layout.prop(settings, "seed")


class RENDER_PT_sunlit_denoise(SunlitRenderPanel, bpy.types.Panel):
    bl_label = "Denoise"
    bl_parent_id = "RENDER_PT_sunlit_sampling"
    bl_options = {"DEFAULT_CLOSED"}

    def draw_header(self, context):
        self.layout.prop(context.scene.sunlit, "use_denoising", text="")

    def draw(self, context):
        settings = context.scene.sunlit
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        ok, why = denoise.available()
        if not ok:
            layout.label(text="Not available: OpenImageDenoise is not in this Blender build",
                         icon="ERROR")
        column = layout.column()
        column.active = settings.use_denoising and ok
        column.prop(settings, "denoising_input_passes")
        column.prop(settings, "denoising_prefilter")
        column = layout.column(heading="Viewport")
        column.active = ok
        column.prop(settings, "use_preview_denoising", text="Denoise")
        row = column.row()
        row.active = ok and settings.use_preview_denoising
        row.prop(settings, "preview_denoising_start_sample")


class RENDER_PT_sunlit_lights(SunlitRenderPanel, bpy.types.Panel):
    """Sampling > Lights: Cycles' Light Tree switch (scene.cycles, 3.5+),
    which Sunlit follows; Blender 3.4 has none and the tree is on."""
    bl_label = "Lights"
    bl_parent_id = "RENDER_PT_sunlit_sampling"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        cycles = getattr(context.scene, "cycles", None)
        if cycles is not None and hasattr(cycles, "use_light_tree"):
            layout.prop(cycles, "use_light_tree", text="Light Tree")
        else:
            layout.label(text="Light Tree: on (this Blender has no setting for it)")


class RENDER_PT_sunlit_light_paths(SunlitRenderPanel, bpy.types.Panel):
    bl_label = "Light Paths"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(context.scene.sunlit, "max_bounces")


def _cycles_settings(layout, context, names):
    """Cycles' own settings of `names` (scene.cycles, which Sunlit renders
    with: session.light_path_params), or a note where the Cycles add-on is
    off and Cycles' defaults apply."""
    cycles = getattr(context.scene, "cycles", None)
    if cycles is None or not all(hasattr(cycles, name) for name, _ in names):
        layout.label(text="Cycles' defaults (enable the Cycles add-on to change them)")
        return
    column = layout.column(align=True)
    for name, text in names:
        column.prop(cycles, name, text=text)


class CyclesLightPathsPanel(SunlitRenderPanel):
    """A sub-panel of Light Paths showing Cycles' settings `NAMES`."""
    bl_parent_id = "RENDER_PT_sunlit_light_paths"
    bl_options = {"DEFAULT_CLOSED"}
    NAMES = ()

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        _cycles_settings(layout, context, self.NAMES)


class RENDER_PT_sunlit_clamping(CyclesLightPathsPanel, bpy.types.Panel):
    bl_label = "Clamping"
    NAMES = (("sample_clamp_direct", "Direct Light"), ("sample_clamp_indirect", "Indirect Light"))


class RENDER_PT_sunlit_caustics(CyclesLightPathsPanel, bpy.types.Panel):
    bl_label = "Caustics"
    NAMES = (("blur_glossy", "Filter Glossy"), ("caustics_reflective", "Reflective"),
             ("caustics_refractive", "Refractive"))


class RENDER_PT_sunlit_film(SunlitRenderPanel, bpy.types.Panel):
    bl_label = "Film"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(context.scene.sunlit, "filter_width")
        layout.prop(context.scene.render, "film_transparent")
        cycles = getattr(context.scene, "cycles", None)
        if cycles is not None and hasattr(cycles, "film_transparent_glass"):
            column = layout.column()
            column.active = context.scene.render.film_transparent
            column.prop(cycles, "film_transparent_glass", text="Transparent Glass")
            row = column.row()
            row.active = context.scene.render.film_transparent and cycles.film_transparent_glass
            row.prop(cycles, "film_transparent_roughness", text="Roughness Threshold")


class RENDER_PT_sunlit_performance(SunlitRenderPanel, bpy.types.Panel):
    bl_label = "Performance"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(context.scene.sunlit, "threads")


class VIEWLAYER_PT_sunlit_passes(SunlitRenderPanel, bpy.types.Panel):
    """The passes Sunlit writes beside Combined (Blender's own Passes panel
    lists Workbench's and EEVEE's, which Sunlit does not write)."""
    bl_label = "Passes"
    bl_context = "view_layer"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        column = layout.column(heading="Always")
        column.label(text="Combined, Denoising Albedo, Denoising Normal")
        layer = context.view_layer
        column = layout.column(heading="Data")
        for flag in ("use_pass_z", "use_pass_mist", "use_pass_normal", "use_pass_uv",
                     "use_pass_object_index", "use_pass_material_index"):
            if hasattr(layer, flag):
                column.prop(layer, flag)
        # Cycles' layout: a column a kind of lobe, headed by its name.
        for kind in ("diffuse", "glossy", "transmission"):
            column = layout.column(heading=kind.title(), align=True)
            for part in ("direct", "indirect", "color"):
                flag = "use_pass_%s_%s" % (kind, part)
                if hasattr(layer, flag):
                    column.prop(layer, flag, text=part.title())
        column = layout.column(heading="Other", align=True)
        for flag in ("use_pass_emit", "use_pass_environment", "use_pass_ambient_occlusion"):
            if hasattr(layer, flag):
                column.prop(layer, flag)
        column.prop(layer.sunlit, "use_pass_shadow_catcher")
        column = layout.column(heading="Cryptomatte")
        for flag in ("use_pass_cryptomatte_object", "use_pass_cryptomatte_material",
                     "use_pass_cryptomatte_asset"):
            if hasattr(layer, flag):
                column.prop(layer, flag, text=flag.rsplit("_", 1)[-1].title())
        if hasattr(layer, "pass_cryptomatte_depth"):
            column.prop(layer, "pass_cryptomatte_depth", text="Levels")


class OBJECT_PT_sunlit_visibility(SunlitRenderPanel, bpy.types.Panel):
    """The object's settings Sunlit reads as Cycles does (Cycles' own panel
    shows for Cycles only): Ray Visibility > Camera, Diffuse, Glossy,
    Transmission and Shadow, Holdout, Shadow Catcher; on a light its Ray
    Visibility (export.set_lamp_visibility). Properties a Blender lacks are
    left out."""
    bl_label = "Sunlit Visibility"
    bl_context = "object"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.object is not None and \
            context.object.type in {"MESH", "CURVE", "SURFACE", "FONT", "META", "LIGHT"}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        obj = context.object
        names = ("visible_camera", "visible_diffuse", "visible_glossy", "visible_transmission")
        if obj.type != "LIGHT":
            names += ("visible_shadow", "is_holdout", "is_shadow_catcher")
        for name in names:
            if hasattr(obj, name):
                layout.prop(obj, name)


CLASSES = (RENDER_PT_sunlit_sampling, RENDER_PT_sunlit_denoise, RENDER_PT_sunlit_lights,
           RENDER_PT_sunlit_light_paths,
           RENDER_PT_sunlit_clamping, RENDER_PT_sunlit_caustics,
           RENDER_PT_sunlit_film, RENDER_PT_sunlit_performance,
           VIEWLAYER_PT_sunlit_passes, OBJECT_PT_sunlit_visibility)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    for panel in _generic_panels():
        panel.COMPAT_ENGINES.add(ENGINE)


def unregister():
    for panel in _generic_panels():
        panel.COMPAT_ENGINES.discard(ENGINE)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
