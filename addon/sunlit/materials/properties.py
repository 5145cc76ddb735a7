"""material.sunlit: how the Sunlit engine renders a Blender material.

Names are fixed by issue 9 (saved .blend files and batch scripts depend on
them); enum items carry fixed numbers so saved files keep their meaning.
The car-paint fields have the names and defaults of `sunlit brdf bake
car-paint`'s options (docs/brdf.md, "Models"); roughness values there are
GGX alphas, as the command takes them, not Blender's perceptual roughness.
"""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, PointerProperty, StringProperty)

KIND_ITEMS = [
    ("AUTO", "Automatic", "Map the material's node tree to the nearest library material", 0),
    ("TABULAR", "Tabular BRDF", "A measured BRDF table from a DDR or MERL file", 1),
    ("CAR_PAINT", "Car Paint", "The library's layered car-paint model, baked into a table", 2),
]


class SunlitMaterialSettings(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=KIND_ITEMS, default="AUTO",
                       description="What Sunlit renders this material as")
    brdf_path: StringProperty(name="BRDF File", subtype="FILE_PATH", default="",
                              description="A DDR table, or a MERL .binary file (resampled "
                                          "at the table resolution)")
    resolution: IntProperty(name="Table Resolution", default=0, min=0, max=256,
                            description="Nodes per axis of a MERL file's or the car paint's "
                                        "table; 0: the default (MERL 32, car paint "
                                        "48 x 160 x 32)")
    # `sunlit brdf bake car-paint` options, same names and defaults.
    albedo: FloatVectorProperty(name="Base Colour", subtype="COLOR", size=3, min=0.0,
                                max=1.0, default=(0.8, 0.8, 0.8),
                                description="The paint's Lambertian base colour (--albedo)")
    coat_ior: FloatProperty(name="Coat IOR", default=1.5, min=1.001, max=4.0,
                            description="Index of refraction of the clear coat (--coat-ior)")
    coat_roughness: FloatProperty(name="Coat Roughness", default=0.03, min=0.001, max=1.0,
                                  precision=3,
                                  description="GGX alpha of the clear coat "
                                              "(--coat-roughness)")
    flake_rgb: FloatVectorProperty(name="Flake Colour", subtype="COLOR", size=3, min=0.0,
                                   max=1.0, default=(0.9, 0.9, 0.9),
                                   description="Reflectance of the flakes (--flake-rgb)")
    flake_rgb_far: FloatVectorProperty(name="Flake Colour Far", subtype="COLOR", size=3,
                                       min=0.0, max=1.0, default=(0.2, 0.5, 0.9),
                                       description="Pearlescent flakes' colour at 90 "
                                                   "degrees (--flake-rgb-far)")
    flake_roughness: FloatProperty(name="Flake Roughness", default=0.25, min=0.001,
                                   max=1.0, precision=3,
                                   description="GGX alpha of the flake normals "
                                               "(--flake-roughness)")
    flake_weight: FloatProperty(name="Flake Weight", default=0.4, min=0.0, max=1.0,
                                description="Fraction of the base covered by flakes "
                                            "(--flake-weight)")
    pearlescent: BoolProperty(name="Pearlescent", default=False,
                              description="Pearlescent flakes instead of metallic ones "
                                          "(--pearlescent)")


def register():
    bpy.utils.register_class(SunlitMaterialSettings)
    bpy.types.Material.sunlit = PointerProperty(type=SunlitMaterialSettings)


def unregister():
    del bpy.types.Material.sunlit
    bpy.utils.unregister_class(SunlitMaterialSettings)
