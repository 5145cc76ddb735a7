"""The sun panel in the World properties (first version: the detection
settings and the last analysis)."""

import bpy


class SUNLIT_PT_world(bpy.types.Panel):
    bl_label = "Sunlit"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "world"

    @classmethod
    def poll(cls, context):
        return context.world is not None

    def draw(self, context):
        settings = context.world.sunlit
        layout = self.layout
        layout.prop(settings, "extract")
        layout.prop(settings, "mode")
        column = layout.column(align=True)
        for name in ("t1_factor", "t3_factor", "radius_deg", "fill", "nits_per_unit"):
            column.prop(settings, name)
        layout.operator("sunlit.analyze_world")
        row = layout.row(align=True)
        row.operator("sunlit.extract_sun")
        row.operator("sunlit.restore_world")


def register():
    bpy.utils.register_class(SUNLIT_PT_world)


def unregister():
    bpy.utils.unregister_class(SUNLIT_PT_world)
