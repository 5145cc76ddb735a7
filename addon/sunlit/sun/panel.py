"""The sun panel in the World properties (the paper's figure 6): the
detection parameters, the mode and its parameters, the operators, and the
read-outs of the last analysis. draw() only reads world.sunlit: the
Analyze operator computes (through the cache) and stores the read-outs."""

import os
import textwrap

import bpy

from .. import extracted, world_hdri


def _azimuth_note(world):
    """A line for the panel when the world's Mapping makes "HDRI azimuth"
    (a turn about the vertical) only part of the story, else None."""
    try:
        mapping = world_hdri.world_mapping(world_hdri.environment_node(world))
    except (world_hdri.WorldHdriError, AttributeError, KeyError):
        return None
    if mapping.rotation is None:
        return "Mapping warps the map: azimuth does not apply"
    if mapping.tilted:
        return "Mapping tilts the map: azimuth = its Z rotation"
    return None

# Characters per line of a warning: the Properties editor's default width
# shows about this many at Blender's default UI scale.
WRAP = 58
# The library's sun_position_mismatch threshold (sunlit.h,
# SUNLIT_CORRECT_SUN_MISMATCH_DEG): beyond it the line is marked.
MISMATCH_DEG = 5.0


class WorldPanel:
    """Where the sun panel and its sub-panels show: the World properties."""
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "world"


class SUNLIT_PT_world(WorldPanel, bpy.types.Panel):
    bl_label = "Sunlit Sun"

    @classmethod
    def poll(cls, context):
        return context.world is not None

    def draw(self, context):
        settings = context.world.sunlit
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(settings, "extract")
        column = layout.column()
        column.active = settings.extract
        column.prop(settings, "mode")
        if settings.mode == "COMPENSATE":
            column.prop(settings, "compensation_ratio")
        if settings.mode != "OFF":
            column.prop(settings, "force_correction")
        layout.operator("sunlit.analyze_world", icon="VIEWZOOM")
        row = layout.row(align=True)
        row.operator("sunlit.extract_sun", icon="LIGHT_SUN")
        row.operator("sunlit.restore_world", icon="LOOP_BACK")
        rec = extracted.shown(context.world)
        if rec is not None:
            layout.label(text="Extracted from %s: %d lamp(s)"
                         % (os.path.basename(rec["original_path"]) or "a packed image",
                            len(extracted.lamps(rec["token"]))), icon="INFO")


class SUNLIT_PT_world_detection(WorldPanel, bpy.types.Panel):
    bl_label = "Detection"
    bl_parent_id = "SUNLIT_PT_world"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        settings = context.world.sunlit
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        for name in ("t1_factor", "t3_factor", "radius_deg", "fill", "nits_per_unit"):
            layout.prop(settings, name)


class SUNLIT_PT_world_reconstruction(WorldPanel, bpy.types.Panel):
    bl_label = "Reconstruction"
    bl_parent_id = "SUNLIT_PT_world"

    @classmethod
    def poll(cls, context):
        return context.world is not None and context.world.sunlit.mode == "RECONSTRUCT"

    def draw(self, context):
        settings = context.world.sunlit
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(settings, "location", expand=True)
        if settings.location == "PLACE":
            layout.prop(settings, "place", icon="WORLD")
        else:
            column = layout.column(align=True)
            column.prop(settings, "latitude")
            column.prop(settings, "longitude")
            column.prop(settings, "elevation_m")
        layout.prop(settings, "date")
        layout.prop(settings, "time")
        layout.prop(settings, "utc_offset_mode")
        if settings.utc_offset_mode == "VALUE":
            layout.prop(settings, "utc_offset")
        layout.prop(settings, "hdri_azimuth_mode")
        if settings.hdri_azimuth_mode == "VALUE":
            layout.prop(settings, "hdri_azimuth")
        note = _azimuth_note(context.scene.world)
        if note:
            layout.label(text=note, icon="INFO")
        layout.prop(settings, "fit")
        layout.prop(settings, "sky_type")
        layout.prop(settings, "sky_pixel_mode")
        if settings.sky_pixel_mode == "PIXEL":
            layout.prop(settings, "sky_pixel")
        layout.operator("sunlit.pick_sky_pixel", text="Pick Sky Pixel in Image Editor",
                        icon="EYEDROPPER")
        if settings.suggested_pixels:
            box = layout.box()
            box.label(text="Suggested sky pixels (best first)")
            for index, pixel in enumerate(settings.suggested_pixels):
                row = box.row()
                row.label(text="(%.4f, %.4f), %.0f° up" % (pixel.u, pixel.v, pixel.elevation))
                row.operator("sunlit.use_sky_pixel", text="Use").index = index


class SUNLIT_PT_world_readouts(WorldPanel, bpy.types.Panel):
    bl_label = "Analysis"
    bl_parent_id = "SUNLIT_PT_world"

    @classmethod
    def poll(cls, context):
        return context.world is not None and bool(context.world.sunlit.analysed_path)

    def draw(self, context):
        settings = context.world.sunlit
        layout = self.layout
        column = layout.column(align=True)
        column.label(text=os.path.basename(settings.analysed_path) or settings.analysed_path,
                     icon="IMAGE_DATA")
        column.label(text="Mode %s, %s" % (settings.analysed_mode.lower(), settings.verdict))
        if settings.scene_kind:
            daylight = settings.scene_kind == "daylight_sun"
            column.label(text="%s (confidence %.2f)" % (settings.scene_kind.replace("_", " "),
                                                        settings.scene_confidence),
                         icon="LIGHT_SUN" if daylight else "LIGHT_AREA")
            for line in textwrap.wrap(settings.scene_evidence, WRAP):
                column.label(text=line, icon="BLANK1")
        box = layout.box()
        grid = box.grid_flow(row_major=True, columns=5, even_columns=False, align=True)
        for title in ("Source", "Up / az °", "Size °", "Flux lx", ""):
            grid.label(text=title)
        for index, source in enumerate(settings.sources):
            grid.label(text="Sun" if source.is_sun else "%d" % (index + 1))
            grid.label(text="%.1f / %.1f" % (source.elevation, source.azimuth))
            grid.label(text="%.3g" % source.angular_size)
            if abs(source.flux_corrected_lx - source.flux_lx) > 1e-9 * abs(source.flux_lx):
                grid.label(text="%.5g → %.5g" % (source.flux_lx, source.flux_corrected_lx))
            else:
                grid.label(text="%.5g" % source.flux_lx)
            grid.label(text="clipped" if source.clipped else "",
                       icon="ERROR" if source.clipped else "NONE")
        column = layout.column(align=True)
        column.label(text="Sun flux %.5g lx measured, %.5g lx corrected (x%.4g)"
                     % (settings.sun_flux_measured, settings.sun_flux_corrected,
                        settings.scale))
        if abs(settings.scale_asked - settings.scale) > 1e-9 * settings.scale_asked:
            column.label(text="The target asked x%.4g; the sources were left as measured"
                         % settings.scale_asked)
        target = ("%.3g" % settings.target_ratio if settings.target_ratio > 0.0
                  else "none (no direct sun)")
        sky = (", fitted CIE type %d" % settings.sky_cie_type
               if settings.sky_cie_type and settings.analysed_mode == "COMPENSATE" else "")
        column.label(text="Sun:sky %.3g, target %s%s" % (settings.sun_sky_ratio, target, sky))
        column.label(text="Dynamic range %.3g" % settings.dynamic_range)
        if settings.fitted_time:
            column.label(text="Fitted %s, HDRI azimuth %.2f°" % (settings.fitted_time,
                                                                settings.fitted_azimuth))
            column.label(text="CIE type %d, sky pixel (%.4f, %.4f)"
                         % (settings.used_sky_type, *settings.used_sky_pixel))
            column.label(text="Model sun %.2f° from the map's at the given time; fit %+.1f min"
                         % (settings.sun_position_mismatch, settings.fit_time_shift),
                         icon="ERROR" if settings.sun_position_mismatch > MISMATCH_DEG
                         else "NONE")
            layout.operator("sunlit.apply_fitted_azimuth", icon="ORIENTATION_GIMBAL")
        if settings.warnings:
            box = layout.box()
            for warning in settings.warnings:
                lines = textwrap.wrap(warning.text, WRAP) or [""]
                box.label(text=lines[0], icon="ERROR")
                for line in lines[1:]:
                    box.label(text=line, icon="BLANK1")


_classes = (SUNLIT_PT_world, SUNLIT_PT_world_detection, SUNLIT_PT_world_reconstruction,
            SUNLIT_PT_world_readouts)

register, unregister = bpy.utils.register_classes_factory(_classes)
