"""Operators: analyse the world's panorama; extract its sun into a Sun
lamp and a residual map; restore the original map."""

import math
import os
import tempfile

import bpy
from mathutils import Vector

from . import native, world_hdri


def _detect(settings, path):
    image = native.Image.load(path)
    if settings.nits_per_unit > 0.0:
        image.nits_per_unit = settings.nits_per_unit
    found = native.detect(image, t1_factor=settings.t1_factor, t3_factor=settings.t3_factor,
                          radius_deg=settings.radius_deg, fill=settings.fill.lower())
    return image, found


class SUNLIT_OT_analyze_world(bpy.types.Operator):
    """Find the sun and other bright sources in the world's HDRI and report
    whether the panorama is physically plausible"""

    bl_idname = "sunlit.analyze_world"
    bl_label = "Analyze World HDRI"
    bl_options = {"REGISTER"}

    def execute(self, context):
        settings = context.scene.sunlit
        try:
            node = world_hdri.environment_node(context.scene.world)
            path = world_hdri.image_path(node)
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
            rotation = world_hdri.rotation_z_deg(node)
            direction = world_hdri.world_direction(sources[0]["direction"], rotation)
            settings.sun_elevation, settings.sun_azimuth = native.elevation_azimuth(direction)
            settings.sun_clipped = sources[0]["clipped"]
        self.report({"INFO"}, "%d source(s); %s; sun:sky %.2f"
                    % (len(sources), report["verdict"], report["sun_sky_ratio"]))
        return {"FINISHED"}


def _output_folder():
    if bpy.data.filepath:
        return bpy.path.abspath("//")
    return tempfile.gettempdir()


class SUNLIT_OT_extract_sun(bpy.types.Operator):
    """Take the brightest source out of the world's HDRI: the world gets the
    residual map and a Sun lamp carries the energy the source held"""

    bl_idname = "sunlit.extract_sun"
    bl_label = "Extract Sun"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        scene = context.scene
        settings = scene.sunlit
        try:
            node = world_hdri.environment_node(scene.world)
            path = world_hdri.image_path(node)
            image, found = _detect(settings, path)
            sources = found.sources
            if not sources:
                self.report({"WARNING"}, "no bright source in %s" % path)
                return {"CANCELLED"}
            residual = found.residual_image()
            stem = os.path.splitext(os.path.basename(path))[0]
            out = os.path.join(_output_folder(), stem + "-residual.exr")
            residual.write_exr(out)
        except (world_hdri.WorldHdriError, native.SunlitError) as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}

        sun = sources[0]
        rotation = world_hdri.rotation_z_deg(node)
        direction = Vector(world_hdri.world_direction(sun["direction"], rotation))
        light_data = bpy.data.lights.new("Sunlit Sun", type="SUN")
        # Cycles' Sun strength is the irradiance (W/m^2, or map units x sr) on
        # a surface facing it, and its angle the full angular diameter.
        rgb = sun["irradiance_rgb"]
        peak = max(rgb)
        light_data.energy = peak
        light_data.color = [c / peak for c in rgb] if peak > 0 else (1.0, 1.0, 1.0)
        light_data.angle = math.radians(2.0 * sun["angular_radius_deg"])
        light = bpy.data.objects.new("Sunlit Sun", light_data)
        scene.collection.objects.link(light)
        light.rotation_mode = "QUATERNION"
        # A Sun lamp shines along its local -Z: away from the sun.
        light.rotation_quaternion = (-direction).to_track_quat("-Z", "Y")

        if not settings.original_image:
            settings.original_image = path
        node.image = bpy.data.images.load(out, check_existing=False)
        self.report({"INFO"}, "sun %.1f deg up at azimuth %.1f; residual %s"
                    % (*native.elevation_azimuth(direction), out))
        return {"FINISHED"}


class SUNLIT_OT_restore_world(bpy.types.Operator):
    """Put the original panorama back into the world"""

    bl_idname = "sunlit.restore_world"
    bl_label = "Restore Original HDRI"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        settings = context.scene.sunlit
        if not settings.original_image:
            self.report({"WARNING"}, "nothing to restore")
            return {"CANCELLED"}
        try:
            node = world_hdri.environment_node(context.scene.world)
        except world_hdri.WorldHdriError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        node.image = bpy.data.images.load(settings.original_image, check_existing=True)
        settings.original_image = ""
        return {"FINISHED"}


_classes = (SUNLIT_OT_analyze_world, SUNLIT_OT_extract_sun, SUNLIT_OT_restore_world)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
