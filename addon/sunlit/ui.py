"""The Sunlit panel in the World properties."""

import os

import bpy

from . import extracted, world_hdri


def _extraction(world):
    """The record of the extraction the world shows, or None."""
    try:
        return extracted.record(world_hdri.environment_node(world).image)
    except world_hdri.WorldHdriError:
        return None


class SUNLIT_PT_world(bpy.types.Panel):
    bl_label = "Sunlit"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "world"

    def draw(self, context):
        settings = context.scene.sunlit
        layout = self.layout
        column = layout.column(align=True)
        column.prop(settings, "t1_factor")
        column.prop(settings, "t3_factor")
        column.prop(settings, "radius_deg")
        column.prop(settings, "fill")
        column.prop(settings, "nits_per_unit")
        layout.operator("sunlit.analyze_world")
        row = layout.row(align=True)
        row.operator("sunlit.extract_sun")
        row.operator("sunlit.restore_world")
        rec = _extraction(context.scene.world)
        if rec is not None:
            layout.label(text="Extracted from %s: %d lamp(s)"
                         % (os.path.basename(rec["original_path"]),
                            len(extracted.lamps(rec["token"]))), icon="LIGHT_SUN")
        if settings.analysed_path:
            box = layout.box()
            box.label(text="%d source(s), %s" % (settings.source_count, settings.verdict))
            if settings.source_count:
                box.label(text="Sun %.1f° up, azimuth %.1f°%s"
                          % (settings.sun_elevation, settings.sun_azimuth,
                             " (clipped)" if settings.sun_clipped else ""))
            box.label(text="Sun:sky %.2f" % settings.sun_sky_ratio)
            box.label(text=settings.report)


def register():
    bpy.utils.register_class(SUNLIT_PT_world)


def unregister():
    bpy.utils.unregister_class(SUNLIT_PT_world)
