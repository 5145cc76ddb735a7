"""world.sunlit: how the world's HDRI is turned into lighting (detection,
correction mode and its parameters) and the read-outs of the last
analysis; the load handler that moves the detection settings of files
saved by the first add-on (scene["sunlit"]) onto the scene's world, and
the load and save handlers that keep the Ratio of files saved before its
default changed.

The settings belong to the world because they describe its panorama: two
scenes sharing a world share its sun. Enum items carry fixed numbers (the
4th element) so that saved files keep their meaning when items are added
or reordered."""

import bpy
from bpy.app.handlers import persistent
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       FloatVectorProperty, IntProperty, PointerProperty, StringProperty)

from .. import compat, native

MODE_ITEMS = [
    ("OFF", "Off", "Extract the sources as parallel lights of the energy the map holds, "
     "without correction", 0),
    ("COMPENSATE", "Compensate", "Raise an underestimated sun to the sun:sky ratio target "
     "(never lowers it; the paper's first algorithm)", 1),
    ("RECONSTRUCT", "Reconstruct", "Give the sun the IES clear-sky flux for the place, date "
     "and time, the map calibrated on an open-sky pixel (the paper's second algorithm)", 2),
]

FILL_ITEMS = [
    ("SURROUND", "Surround", "Fill the sources' pixels from the sky around them", 1),
    ("ZERO", "Zero", "Zero the sources' pixels, as the paper does", 0),
]

RATIO_ITEMS = [
    ("FITTED", "Fitted sky", "The ratio of the sky the map shows: the CIE type fitted to its "
     "open sky gives the IES clear ratio (types 11-15) or the partly cloudy one (6-10) at the "
     "sun's elevation; an overcast type (1-5) has no direct sun, so the sources stay as "
     "measured", 2),
    ("IES", "IES clear sky", "The IES clear-sky ratio at the sun's elevation "
     "(0.94 at 10 deg, 4.5 at 40 deg, 6.3 at 90 deg)", 1),
    ("FIXED_4", "Fixed 4:1", "The paper's sun:sky ratio of 4 (holds for a sun 35-40 deg high)", 0),
]
# The Ratio's default before Fitted sky existed: a world saved then without
# the ratio stored (Blender stores a property only once it is set) meant
# this one.
RATIO_DEFAULT_BEFORE_FITTED = "IES"

LOCATION_ITEMS = [
    ("PLACE", "Place", "A named place of the library's table", 0),
    ("COORDINATES", "Coordinates", "Latitude, longitude and elevation", 1),
]

OFFSET_ITEMS = [
    ("AUTO", "Auto", "The place's time zone on that date (daylight saving included)", 0),
    ("VALUE", "Value", "The UTC offset given here", 1),
]

AZIMUTH_ITEMS = [
    ("MAPPING", "Mapping", "The Z rotation of the world's Mapping node", 0),
    ("VALUE", "Value", "The azimuth given here", 1),
]

# The item's number is the CIE S 011 type itself; 0 lets the library pick the
# best fitting type.
SKY_TYPE_ITEMS = [("AUTO", "Auto", "The best fitting of the 15 CIE types", 0)] + [
    ("TYPE_%d" % n, "CIE type %d" % n, "CIE S 011/E:2003 general sky type %d" % n, n)
    for n in range(1, 16)]

SKY_PIXEL_ITEMS = [
    ("AUTO", "Auto", "The best suggested open-sky pixel", 0),
    ("PIXEL", "Pixel", "The (u, v) given here (v = 0 at the top row)", 1),
]

# The detection fields of the first add-on's scene.sunlit, moved here.
DETECTION_FIELDS = ("t1_factor", "t3_factor", "radius_deg", "fill", "nits_per_unit")
# Its read-outs (kept under the same names).
OLD_READOUT_FIELDS = ("analysed_path", "report", "source_count", "sun_elevation", "sun_azimuth",
                      "sun_clipped", "sun_sky_ratio", "verdict", "original_image")


def _place_search(self, context, edit_text):
    """Names of the library's places for the place field's search list."""
    try:
        names = [p["name"] for p in native.locations()]
    except (OSError, native.SunlitError):
        return []
    text = edit_text.lower()
    return [n for n in names if text in n.lower()]


class SunlitSource(bpy.types.PropertyGroup):
    """One detected source as the panel shows it (world frame)."""
    elevation: FloatProperty(name="Elevation", description="Degrees above the horizon")
    azimuth: FloatProperty(name="Azimuth", description="Degrees from north (+Y) towards "
                           "east (+X), in the world (after the Mapping rotation)")
    angular_size: FloatProperty(name="Angular size",
                                description="Diameter of the disc that casts the shadow, degrees")
    flux_lx: FloatProperty(name="Flux", description="Illuminance at normal incidence, lux "
                           "(map units when the map has no absolute scale)")
    flux_corrected_lx: FloatProperty(name="Corrected flux", description="After the mode's "
                                     "correction, lux")
    clipped: BoolProperty(name="Clipped")
    is_sun: BoolProperty(name="Sun")


class SunlitSkyPixel(bpy.types.PropertyGroup):
    """A suggested open-sky calibration pixel."""
    u: FloatProperty(name="u")
    v: FloatProperty(name="v")
    elevation: FloatProperty(name="Elevation")
    score: FloatProperty(name="Score")


class SunlitText(bpy.types.PropertyGroup):
    text: StringProperty(name="Text")


class SunlitWorldSettings(bpy.types.PropertyGroup):
    extract: BoolProperty(name="Extract Sun", default=True,
                          description="Light the scene with the panorama's bright sources as "
                                      "parallel lights and the residual map")
    mode: EnumProperty(name="Mode", items=MODE_ITEMS, default="COMPENSATE",
                       description="Correction of the extracted sun")
    # The extracted sun's light group (View Layer > Light Groups); empty:
    # the world's own (World > Settings > Light Group), as the sun is part
    # of the world's map in Blender.
    sun_lightgroup: StringProperty(
        name="Sun Light Group", default="",
        description="The view layer's light group of the extracted sun, to grade it apart "
                    "from the sky in the compositor (empty: the world's light group)")
    # ---- detection (paper section 2; docs/detection.md) ----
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
    # ---- compensation (paper section 4, first algorithm) ----
    compensation_ratio: EnumProperty(name="Ratio", items=RATIO_ITEMS, default="FITTED",
                                     description="Target sun:sky horizontal illuminance ratio")
    # The paper's corrections assume daylight with a sun; the library
    # classifies the map first and leaves the sources of any other kind
    # (a studio, an interior, a night, an overcast day) as measured.
    force_correction: BoolProperty(name="Force Correction", default=False,
                                   description="Correct the sources even when the map is not "
                                               "daylight with a sun (the lamps of a studio or "
                                               "an interior, a night, an overcast sky)")
    # ---- reconstruction (paper section 4, second algorithm) ----
    location: EnumProperty(name="Location", items=LOCATION_ITEMS, default="PLACE")
    place: StringProperty(name="Place", default="", search=_place_search,
                          description="A place of the library's table (sunlit sunpos "
                                      "--list-locations)")
    latitude: FloatProperty(name="Latitude", default=0.0, min=-90.0, max=90.0,
                            description="Degrees, north positive")
    longitude: FloatProperty(name="Longitude", default=0.0, min=-180.0, max=180.0,
                             description="Degrees, east positive")
    elevation_m: FloatProperty(name="Elevation", default=0.0, min=-500.0, max=9000.0,
                               description="The site's height above sea level, metres")
    date: StringProperty(name="Date", default="2024-06-21",
                         description="Local date of the photograph, YYYY-MM-DD")
    time: StringProperty(name="Time", default="12:00",
                         description="Local clock time of the photograph, HH:MM[:SS]")
    utc_offset_mode: EnumProperty(name="UTC offset", items=OFFSET_ITEMS, default="AUTO")
    utc_offset: FloatProperty(name="UTC offset", default=0.0, min=-14.0, max=14.0,
                              description="Hours east of UTC (+02:00 is 2)")
    hdri_azimuth_mode: EnumProperty(name="HDRI azimuth", items=AZIMUTH_ITEMS, default="MAPPING")
    hdri_azimuth: FloatProperty(name="HDRI azimuth", default=0.0, min=-360.0, max=360.0,
                                description="The panorama's rotation about Z, degrees "
                                            "(as the Mapping node's)")
    fit: BoolProperty(name="Fit time and azimuth", default=False,
                      description="Shift the time and the azimuth so the model sun meets "
                                  "the detected one")
    sky_type: EnumProperty(name="Sky type", items=SKY_TYPE_ITEMS, default="AUTO")
    sky_pixel_mode: EnumProperty(name="Sky pixel", items=SKY_PIXEL_ITEMS, default="AUTO")
    sky_pixel: FloatVectorProperty(name="Sky pixel", size=2, default=(0.5, 0.1), min=0.0,
                                   max=1.0, description="Open-sky calibration pixel (u, v), "
                                                        "v = 0 at the top row")
    # ---- read-outs of the last analysis (the panel shows them) ----
    analysed_path: StringProperty(name="Analysed file")
    analysed_mode: StringProperty(name="Analysed mode")
    report: StringProperty(name="Report")
    source_count: IntProperty(name="Sources")
    sources: CollectionProperty(type=SunlitSource)
    sun_elevation: FloatProperty(name="Sun elevation")
    sun_azimuth: FloatProperty(name="Sun azimuth")
    sun_clipped: BoolProperty(name="Clipped")
    sun_sky_ratio: FloatProperty(name="Sun:sky")
    target_ratio: FloatProperty(name="Target sun:sky")
    sun_flux_measured: FloatProperty(name="Measured sun flux")
    sun_flux_corrected: FloatProperty(name="Corrected sun flux")
    scale: FloatProperty(name="Scale", default=1.0)
    dynamic_range: FloatProperty(name="Dynamic range")
    verdict: StringProperty(name="Verdict")
    scene_kind: StringProperty(name="Kind", description="What kind of panorama the library "
                               "found (daylight_sun, daylight_no_sun, twilight, night, "
                               "interior, studio)")
    scene_confidence: FloatProperty(name="Confidence", description="0.5 (on a threshold) to 1")
    scene_evidence: StringProperty(name="Evidence", description="The measured facts the "
                                   "kind rests on, comma separated")
    scale_asked: FloatProperty(name="Scale asked", default=1.0,
                               description="The scale the correction's target asked for, "
                                           "applied or not")
    sky_cie_type: IntProperty(name="Fitted CIE type", description="The CIE type that fits "
                              "the open sky best (0: none could be fitted)")
    sun_position_mismatch: FloatProperty(name="Sun position mismatch",
                                         description="Degrees between the model sun at the "
                                                     "given time and azimuth and the map's")
    fit_time_shift: FloatProperty(name="Fit time shift", description="Minutes the fit moved "
                                  "the time by")
    fitted_time: StringProperty(name="Fitted time")
    fitted_azimuth: FloatProperty(name="Fitted azimuth")
    used_sky_type: IntProperty(name="Sky type used")
    used_sky_pixel: FloatVectorProperty(name="Sky pixel used", size=2)
    warnings: CollectionProperty(type=SunlitText)
    suggested_pixels: CollectionProperty(type=SunlitSkyPixel)
    # Informative only: Restore and a second Extract read the original from
    # the residual image itself (extracted.py), which follows its world.
    original_image: StringProperty(name="Original image",
                                   description="The panorama the last Extract Sun worked from")


def store_readouts(settings, summary):
    """Keep an analysis summary (sun.lighting) on world.sunlit, where the
    panel reads it (draw() computes nothing)."""
    sources = summary.get("sources", [])
    settings.analysed_path = summary.get("panorama") or ""
    settings.analysed_mode = summary.get("mode", "")
    settings.verdict = summary.get("verdict", "")
    settings.source_count = len(sources)
    settings.sources.clear()
    for source in sources:
        item = settings.sources.add()
        item.elevation = source["elevation_deg"]
        item.azimuth = source["azimuth_deg"]
        item.angular_size = source["angular_size_deg"]
        item.flux_lx = source["flux_lx"]
        item.flux_corrected_lx = source["flux_corrected_lx"]
        item.clipped = source["clipped"]
        item.is_sun = source["is_sun"]
    sun = summary.get("sun_index")
    if sources:
        chosen = sources[sun] if sun is not None and 0 <= sun < len(sources) else sources[0]
        settings.sun_elevation = chosen["elevation_deg"]
        settings.sun_azimuth = chosen["azimuth_deg"]
        settings.sun_clipped = chosen["clipped"]
    settings.sun_sky_ratio = summary.get("sun_sky_ratio") or 0.0
    settings.target_ratio = summary.get("target_ratio") or 0.0
    settings.sun_flux_measured = summary.get("sun_flux_measured_lx", 0.0)
    settings.sun_flux_corrected = summary.get("sun_flux_corrected_lx", 0.0)
    settings.scale = summary.get("scale", 1.0)
    settings.dynamic_range = summary.get("dynamic_range") or 0.0
    settings.scene_kind = summary.get("scene_kind") or ""
    settings.scene_confidence = summary.get("scene_confidence") or 0.0
    settings.scene_evidence = ", ".join(summary.get("scene_evidence", []))
    settings.scale_asked = summary.get("scale_asked", settings.scale)
    settings.sky_cie_type = summary.get("sky_cie_type") or 0
    rec = summary.get("reconstruction")
    settings.sun_position_mismatch = rec["sun_position_mismatch_deg"] if rec else 0.0
    settings.fit_time_shift = rec["time_shift_minutes"] if rec else 0.0
    settings.fitted_time = rec["fitted_time"] if rec else ""
    settings.fitted_azimuth = rec["hdri_azimuth_deg"] if rec else 0.0
    settings.used_sky_type = rec["sky_type"] if rec else 0
    settings.used_sky_pixel = rec["sky_pixel"] if rec else (0.0, 0.0)
    settings.warnings.clear()
    # The panel names the map above its warnings: each without it.
    prefix = "%s: " % summary.get("panorama")
    for text in summary.get("warnings", []):
        settings.warnings.add().text = text[len(prefix):] if text.startswith(prefix) else text
    settings.suggested_pixels.clear()
    for pixel in summary.get("suggested_sky_pixels", []):
        item = settings.suggested_pixels.add()
        item.u, item.v = pixel["u"], pixel["v"]
        item.elevation = pixel["elevation_deg"]
        item.score = pixel["score"]
    settings.report = "; ".join(summary.get("warnings", [])) or "no warnings"


# ---- migration of files saved by the first add-on ------------------------------

def _old_groups(scene):
    """The ID property groups holding what the first add-on stored as
    scene.sunlit. Blender up to 4.x keeps bpy.props values among the ID's
    custom properties (scene["sunlit"]); 5.0 keeps them apart, as system
    properties, and reads an older file's values into both (compat)."""
    return [group for group in compat.id_property_groups(scene, "sunlit")
            if any(name in group for name in DETECTION_FIELDS + OLD_READOUT_FIELDS)]


def migrate_scene(scene):
    """Move the first add-on's fields from scene["sunlit"] onto the scene's
    world's world.sunlit, once: they are deleted from the scene after the
    move, so a value changed later is never overwritten. A scene without a
    world keeps them until it has one. Returns the names moved."""
    groups = _old_groups(scene)
    if not groups or scene.world is None:
        return []
    target = scene.world.sunlit
    moved = []
    for name in DETECTION_FIELDS + OLD_READOUT_FIELDS:
        holders = [group for group in groups if name in group]
        if not holders:
            continue
        value = holders[0][name]
        if name == "fill":
            # An enum is stored as its item's number; the numbers are the
            # same in both add-ons.
            value = {item[3]: item[0] for item in FILL_ITEMS}.get(int(value), "SURROUND")
        try:
            setattr(target, name, value)
            moved.append(name)
        except (TypeError, ValueError):
            pass  # a value this version cannot hold: the default stays
        for group in holders:
            del group[name]
    return moved


def _ratio_stored(world):
    return any("compensation_ratio" in group
               for group in compat.id_property_groups(world, "sunlit"))


def keep_earlier_ratio(world):
    """Give a world saved before the Fitted sky ratio existed the Ratio it
    was corrected with.

    Blender stores a property in the file only once it has been set, so a
    world that kept the earlier default (IES) has settings but no ratio,
    and would read as today's default (Fitted sky): an old file would
    render differently. Such a world gets IES stored. A file saved now
    always stores the ratio of a world with settings (save_pre), so its
    default stays. Returns whether the world was changed."""
    if world.library is not None or _ratio_stored(world) \
            or not compat.id_property_groups(world, "sunlit"):
        return False
    world.sunlit.compensation_ratio = RATIO_DEFAULT_BEFORE_FITTED
    return True


@persistent
def load_post(*_args):
    for scene in bpy.data.scenes:
        migrate_scene(scene)
    # After the migration: a world that just received 0.1.0's settings is
    # an earlier add-on's too.
    for world in bpy.data.worlds:
        keep_earlier_ratio(world)


@persistent
def save_pre(*_args):
    """Store the ratio of every world with settings, default or not, so
    that the file never reads as one saved before the Fitted sky ratio
    (keep_earlier_ratio)."""
    for world in bpy.data.worlds:
        if world.library is None and compat.id_property_groups(world, "sunlit") \
                and not _ratio_stored(world):
            world.sunlit.compensation_ratio = world.sunlit.compensation_ratio


_classes = (SunlitSource, SunlitSkyPixel, SunlitText, SunlitWorldSettings)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)
    bpy.types.World.sunlit = PointerProperty(type=SunlitWorldSettings)
    if load_post not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(load_post)
    if save_pre not in bpy.app.handlers.save_pre:
        bpy.app.handlers.save_pre.append(save_pre)


def unregister():
    if save_pre in bpy.app.handlers.save_pre:
        bpy.app.handlers.save_pre.remove(save_pre)
    if load_post in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(load_post)
    del bpy.types.World.sunlit
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
