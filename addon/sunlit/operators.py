"""Operators: analyse the world's panorama; extract its bright sources into
Sun lamps and a residual map; restore the original map. The idnames are
frozen: scripts call them."""

import math
import tempfile

import bpy
from mathutils import Vector

from . import extracted, native, world_hdri


def _detect(settings, path):
    image = native.Image.load(path)
    if settings.nits_per_unit > 0.0:
        image.nits_per_unit = settings.nits_per_unit
    found = native.detect(image, t1_factor=settings.t1_factor, t3_factor=settings.t3_factor,
                          radius_deg=settings.radius_deg, fill=settings.fill.lower())
    return image, found


class SUNLIT_OT_analyze_world(bpy.types.Operator):
    """Find the sun and other bright sources in the world's HDRI (the
    original map when the world shows a residual) and report whether the
    panorama is physically plausible"""

    bl_idname = "sunlit.analyze_world"
    bl_label = "Analyze World HDRI"
    bl_options = {"REGISTER"}

    def execute(self, context):
        settings = context.scene.world.sunlit
        try:
            node = world_hdri.environment_node(context.scene.world)
            path = _original_path(node)
            image, found = _detect(settings, path)
            report = native.analyze(image, found)
        except (world_hdri.WorldHdriError, native.SunlitError) as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        sources = found.sources
        settings.analysed_path = path
        settings.source_count = len(sources)
        settings.verdict = report["verdict"]
        settings.sun_sky_ratio = report["sun_sky_ratio"]
        settings.report = ", ".join(report["warnings"]) or "no warnings"
        if sources:
            sun = next((s for s in sources if s["is_sun"]), sources[0])
            rotation = world_hdri.rotation_z_deg(node)
            direction = world_hdri.world_direction(sun["direction"], rotation)
            settings.sun_elevation, settings.sun_azimuth = native.elevation_azimuth(direction)
            settings.sun_clipped = sun["clipped"]
        self.report({"INFO"}, "%d source(s); %s; sun:sky %.2f"
                    % (len(sources), report["verdict"], report["sun_sky_ratio"]))
        return {"FINISHED"}


def _output_folder():
    if bpy.data.filepath:
        return bpy.path.abspath("//")
    return tempfile.gettempdir()


def _luminance(rgb):
    """Luminance of linear Rec. 709 RGB (ITU-R BT.709 primaries, the
    library's sunlit_luminance weights)."""
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]


def _original_path(node):
    """The map to work from: the original behind a residual Extract wrote,
    else the node's own image file."""
    rec = extracted.record(node.image)
    return rec["original_path"] if rec else world_hdri.image_path(node)


def _add_lamp(scene, source, index, rotation, scale, token):
    """A Sun lamp standing in for one source: the direction it came from,
    the whole region's energy, the disc's size.

    Cycles and EEVEE give a Sun lamp of strength S and colour C the
    irradiance S * C on a surface facing it (W/m^2, here map units x sr,
    times the world's strength). The source's irradiance_rgb is that
    quantity measured on the map, so S is its luminance times the factor
    the world applies to the map, and C is daylight_rgb (luminance 1:
    the source's own colour, or a daylight white when that colour is
    implausible). The angle is the full diameter of the disc that casts
    the shadow (2 x disc_radius_deg: the solar disc for the sun)."""
    direction = Vector(world_hdri.world_direction(source["direction"], rotation))
    name = "Sunlit Sun" if source["is_sun"] else "Sunlit Source %d" % (index + 1)
    data = bpy.data.lights.new(name, type="SUN")
    colour = source["daylight_rgb"]
    if not _luminance(colour) > 0.0:
        colour = (1.0, 1.0, 1.0)
    # Dividing by the colour's luminance (1 as the library documents it)
    # keeps S x luminance(C) equal to the source's luminance whatever the
    # colour's normalisation.
    data.energy = _luminance(source["irradiance_rgb"]) / _luminance(colour) * scale
    data.color = colour
    data.angle = math.radians(2.0 * source["disc_radius_deg"])
    extracted.tag(data, token)
    lamp = bpy.data.objects.new(name, data)
    extracted.tag(lamp, token)
    scene.collection.objects.link(lamp)
    lamp.rotation_mode = "QUATERNION"
    # A Sun lamp shines along its local -Z: away from the source.
    lamp.rotation_quaternion = (-direction).to_track_quat("-Z", "Y")
    return lamp


class SUNLIT_OT_extract_sun(bpy.types.Operator):
    """Take the bright sources out of the world's HDRI: the world gets the
    residual map and one Sun lamp per source carries the energy it held.
    On a world already extracted, start again from the original map"""

    bl_idname = "sunlit.extract_sun"
    bl_label = "Extract Sun"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        scene = context.scene
        settings = scene.world.sunlit
        # Everything that can fail happens before the scene is touched, so
        # a failure leaves the world as it was.
        try:
            node = world_hdri.environment_node(scene.world)
            previous = extracted.record(node.image)
            path = _original_path(node)
            scale = world_hdri.map_scale(scene.world, node)
            image, found = _detect(settings, path)
            sources = found.sources
            if not sources:
                self.report({"WARNING"}, "no bright source in %s" % path)
                return {"CANCELLED"}
            dark = [i + 1 for i, s in enumerate(sources) if not _luminance(s["irradiance_rgb"]) > 0]
            if dark:
                # A lamp cannot emit negative light: the residual would
                # lose energy no lamp gives back.
                self.report({"WARNING"}, "source(s) %s of %s carry no positive energy; "
                            "nothing extracted" % (dark, path))
                return {"CANCELLED"}
            with found.residual_image() as residual:
                out = extracted.write_residual(residual, path, _output_folder())
            residual_image = bpy.data.images.load(out, check_existing=False)
            if bpy.data.filepath and context.preferences.filepaths.use_relative_paths:
                # Beside the .blend file: relative, so the project can move.
                residual_image.filepath = bpy.path.relpath(out)
            original = extracted.original_image(previous) if previous else node.image
        except world_hdri.UnevaluableWorld as error:
            self.report({"WARNING"}, "%s; nothing extracted" % error)
            return {"CANCELLED"}
        except (world_hdri.WorldHdriError, native.SunlitError, OSError, RuntimeError) as error:
            # RuntimeError: Blender could not load an image file.
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}

        if previous:
            old = node.image
            node.image = original
            extracted.remove(previous["token"], old)
        token = extracted.new_token()
        extracted.tag_image(residual_image, token, path, original)
        rotation = world_hdri.rotation_z_deg(node)
        added = [_add_lamp(scene, s, i, rotation, scale, token) for i, s in enumerate(sources)]
        node.image = residual_image
        settings.original_image = path

        # A corrupted file's colour (a blue "sun") is not trusted: its lamp is
        # a daylight white of the same luminance (docs/detection.md, Colour).
        untrusted = [i + 1 for i, s in enumerate(sources) if not s["colour_plausible"]]
        settings.report = ("source(s) %s: colour implausible for daylight or a lamp, lit in "
                           "daylight white" % untrusted) if untrusted else ""
        if untrusted:
            self.report({"WARNING"}, "%s of %s" % (settings.report, path))
        sun = next((s for s in sources if s["is_sun"]), sources[0])
        direction = world_hdri.world_direction(sun["direction"], rotation)
        self.report({"INFO"}, "%d lamp(s); %s %.1f deg up at azimuth %.1f; residual %s"
                    % (len(added), "sun" if sun["is_sun"] else "brightest source",
                       *native.elevation_azimuth(direction), out))
        return {"FINISHED"}


class SUNLIT_OT_restore_world(bpy.types.Operator):
    """Put the original panorama back into the world and remove the lamps
    and residual image Extract Sun added (and nothing else)"""

    bl_idname = "sunlit.restore_world"
    bl_label = "Restore Original HDRI"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        settings = context.scene.world.sunlit
        try:
            node = world_hdri.environment_node(context.scene.world)
        except world_hdri.WorldHdriError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        rec = extracted.record(node.image)
        if rec is None:
            self.report({"WARNING"}, "the world does not show a residual of Extract Sun; "
                        "nothing to restore")
            return {"CANCELLED"}
        try:
            original = extracted.original_image(rec)
        except RuntimeError as error:  # the original file is gone
            self.report({"ERROR"}, "cannot load the original map %s: %s"
                        % (rec["original_path"], error))
            return {"CANCELLED"}
        residual = node.image
        node.image = original
        removed = extracted.remove(rec["token"], residual)
        settings.original_image = ""
        self.report({"INFO"}, "restored %s; removed %d lamp(s)" % (rec["original_path"], removed))
        return {"FINISHED"}


_classes = (SUNLIT_OT_analyze_world, SUNLIT_OT_extract_sun, SUNLIT_OT_restore_world)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
