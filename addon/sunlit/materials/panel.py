"""The Sunlit section of the Material properties, shown when the render
engine is Sunlit."""

import bpy


class SUNLIT_PT_material(bpy.types.Panel):
    bl_label = "Sunlit"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "material"
    COMPAT_ENGINES = {"SUNLIT"}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES and context.material is not None

    def draw(self, context):
        settings = context.material.sunlit
        layout = self.layout
        layout.use_property_split = True
        layout.prop(settings, "kind")
        if settings.kind == "TABULAR":
            layout.prop(settings, "brdf_path")
            row = layout.row()
            row.active = settings.brdf_path.lower().endswith(".binary")
            row.prop(settings, "resolution")
        elif settings.kind == "CAR_PAINT":
            column = layout.column()
            for name in ("albedo", "coat_ior", "coat_roughness", "flake_rgb",
                         "flake_rgb_far", "flake_roughness", "flake_weight",
                         "pearlescent", "resolution"):
                column.prop(settings, name)
        else:
            layout.label(text="The node tree is mapped to the nearest Sunlit material",
                         icon="NODETREE")


def register():
    bpy.utils.register_class(SUNLIT_PT_material)


def unregister():
    bpy.utils.unregister_class(SUNLIT_PT_material)
