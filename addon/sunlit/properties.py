"""The add-on's settings and last results, stored on the scene."""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty,
                       PointerProperty, StringProperty)

# Enum items carry fixed numbers so saved files keep their meaning if items
# are added or reordered.
FILL_ITEMS = [
    ("SURROUND", "Surround", "Fill the sun's pixels from the sky around them", 1),
    ("ZERO", "Zero", "Zero the sun's pixels, as the paper does", 0),
]


class SunlitSettings(bpy.types.PropertyGroup):
    t1_factor: FloatProperty(name="T1 factor", default=30.0, min=1.0, soft_max=1000.0,
                             description="A pixel may seed a source above T1 = this x the "
                                         "mean of its 45 degree segment")
    t3_factor: FloatProperty(name="T3 factor", default=3.0, min=0.1, soft_max=100.0,
                             description="A source's pixels are above T3 = this x the "
                                         "segment mean")
    radius_deg: FloatProperty(name="Radius", default=6.0, min=0.05, max=90.0,
                              description="Largest angular radius of one source, degrees")
    fill: EnumProperty(name="Fill", items=FILL_ITEMS, default="SURROUND")
    nits_per_unit: FloatProperty(name="Nits per unit", default=0.0, min=0.0,
                                 description="cd/m^2 per unit of pixel luminance "
                                             "(0: from the file, else 1)")
    # Results of the last analysis (read-only in the panel).
    analysed_path: StringProperty(name="Analysed file")
    report: StringProperty(name="Report")
    source_count: IntProperty(name="Sources")
    sun_elevation: FloatProperty(name="Sun elevation")
    sun_azimuth: FloatProperty(name="Sun azimuth")
    sun_clipped: BoolProperty(name="Clipped")
    sun_sky_ratio: FloatProperty(name="Sun:sky")
    verdict: StringProperty(name="Verdict")
    # Informative only: Restore and a second Extract read the original from
    # the residual image itself (extracted.py), which follows its world.
    original_image: StringProperty(name="Original image",
                                   description="The panorama the last Extract Sun worked from")


def register():
    bpy.utils.register_class(SunlitSettings)
    bpy.types.Scene.sunlit = PointerProperty(type=SunlitSettings)


def unregister():
    del bpy.types.Scene.sunlit
    bpy.utils.unregister_class(SunlitSettings)
