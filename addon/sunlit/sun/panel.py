"""The sun panel in the World properties (the paper's figure 6): the
detection parameters, the mode and its parameters, the operators, and the
read-outs of the last analysis. draw() only reads world.sunlit: the
Analyze operator computes (through the cache) and stores the read-outs."""

import os

import bpy

from .. import extracted, world_hdri
from ..readout_text import DEFAULT_REGION_PX, chars_per_line, verdict_words, words, wrap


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
        layer = getattr(context, "view_layer", None)  # none when drawn for a script
        if layer is not None and hasattr(layer, "lightgroups"):
            # Among the view layer's Light Groups (Blender 3.2+).
            column.prop_search(settings, "sun_lightgroup", layer, "lightgroups")
        layout.operator("sunlit.analyze_world", icon="VIEWZOOM")
        # One above the other: side by side, "Restore Original HDRI" is cut
        # at the Properties editor's default width.
        column = layout.column(align=True)
        column.operator("sunlit.extract_sun", icon="LIGHT_SUN")
        column.operator("sunlit.restore_world", icon="LOOP_BACK")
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
                row = box.split(factor=0.7)
                row.label(text="%.4f, %.4f, %.0f° up" % (pixel.u, pixel.v, pixel.elevation))
                row.operator("sunlit.use_sky_pixel", text="Use").index = index


def _row(layout, label, value, icon="NONE"):
    """One read-out as a label and its value, in two columns that keep
    their share of any width (the Properties editor's default included)."""
    split = layout.split(factor=0.45)
    split.label(text=label)
    split.label(text=value, icon=icon)


def _wrapped(layout, text, width, icon):
    lines = wrap(text, width)
    layout.label(text=lines[0], icon=icon)
    for line in lines[1:]:
        layout.label(text=line, icon="BLANK1")


class SUNLIT_PT_world_readouts(WorldPanel, bpy.types.Panel):
    """The last analysis, laid out for the Properties editor's default
    width: a box per source with a row per value, the verdict in words,
    long texts wrapped to the region's width."""
    bl_label = "Analysis"
    bl_parent_id = "SUNLIT_PT_world"

    @classmethod
    def poll(cls, context):
        return context.world is not None and bool(context.world.sunlit.analysed_path)

    def draw(self, context):
        settings = context.world.sunlit
        layout = self.layout
        region = getattr(context, "region", None)
        width = chars_per_line(region.width if region is not None else DEFAULT_REGION_PX,
                               bpy.context.preferences.system.ui_scale)
        column = layout.column(align=True)
        column.label(text=os.path.basename(settings.analysed_path) or settings.analysed_path,
                     icon="IMAGE_DATA")
        _row(column, "Mode", words(settings.analysed_mode.lower()))
        _wrapped(column, verdict_words(settings.verdict), width, "INFO")
        if settings.scene_kind:
            daylight = settings.scene_kind == "daylight_sun"
            _wrapped(column, "%s (confidence %.2f)" % (words(settings.scene_kind),
                                                       settings.scene_confidence),
                     width, "LIGHT_SUN" if daylight else "LIGHT_AREA")
            for line in wrap(settings.scene_evidence, width) if settings.scene_evidence else []:
                column.label(text=line, icon="BLANK1")
        for index, source in enumerate(settings.sources):
            box = layout.box().column(align=True)
            box.label(text="Sun" if source.is_sun else "Source %d" % (index + 1),
                      icon="LIGHT_SUN" if source.is_sun else "LIGHT_POINT")
            _row(box, "Elevation", "%.1f°" % source.elevation)
            _row(box, "Azimuth", "%.1f°" % source.azimuth)
            _row(box, "Size", "%.3g°" % source.angular_size)
            _row(box, "Flux", "%.5g lx" % source.flux_lx)
            if abs(source.flux_corrected_lx - source.flux_lx) > 1e-9 * abs(source.flux_lx):
                _row(box, "Corrected", "%.5g lx" % source.flux_corrected_lx)
            if source.clipped:
                _row(box, "Clipped", "a lower bound", icon="ERROR")
        column = layout.column(align=True)
        _row(column, "Sun measured", "%.5g lx" % settings.sun_flux_measured)
        _row(column, "Sun corrected", "%.5g lx" % settings.sun_flux_corrected)
        _row(column, "Correction", "× %.4g" % settings.scale)
        if abs(settings.scale_asked - settings.scale) > 1e-9 * settings.scale_asked:
            _row(column, "Target asked", "× %.4g" % settings.scale_asked)
            _wrapped(column, "The sources were left as measured", width, "INFO")
        _row(column, "Sun:sky", "%.3g" % settings.sun_sky_ratio)
        _row(column, "Target", "%.3g" % settings.target_ratio if settings.target_ratio > 0.0
             else "none (no direct sun)")
        if settings.sky_cie_type and settings.analysed_mode == "COMPENSATE":
            _row(column, "Fitted sky", "CIE type %d" % settings.sky_cie_type)
        _row(column, "Dynamic range", "%.3g" % settings.dynamic_range)
        if settings.fitted_time:
            # ISO 8601 ("2024-09-20T09:14:30+02:00") is too long for one
            # value at the default width: the date, then the time and offset.
            day, _, clock = settings.fitted_time.partition("T")
            _row(column, "Fitted date", day)
            if clock:
                _row(column, "Fitted time", clock)
            _row(column, "HDRI azimuth", "%.2f°" % settings.fitted_azimuth)
            _row(column, "Sky", "CIE type %d" % settings.used_sky_type)
            _row(column, "Sky pixel", "%.4f, %.4f" % tuple(settings.used_sky_pixel))
            _row(column, "Model sun off", "%.2f°" % settings.sun_position_mismatch,
                 icon="ERROR" if settings.sun_position_mismatch > MISMATCH_DEG else "NONE")
            _row(column, "Fit shift", "%+.1f min" % settings.fit_time_shift)
            layout.operator("sunlit.apply_fitted_azimuth", icon="ORIENTATION_GIMBAL")
        if settings.warnings:
            box = layout.box().column(align=True)
            for warning in settings.warnings:
                _wrapped(box, warning.text, width, "ERROR")


_classes = (SUNLIT_PT_world, SUNLIT_PT_world_detection, SUNLIT_PT_world_reconstruction,
            SUNLIT_PT_world_readouts)

register, unregister = bpy.utils.register_classes_factory(_classes)
