"""Operators of the sun panel: analyse the world's panorama (read-outs);
extract its bright sources into Sun lamps, with the mode's correction, and
a residual map; restore the original map; choose the reconstruction's sky
pixel (a suggested one, typed, or clicked in an Image Editor). The idnames
analyze_world, extract_sun and restore_world are frozen: scripts call them."""

import math
import tempfile

import bpy
from bpy.props import FloatProperty, IntProperty
from mathutils import Vector

from . import extracted, native, world_hdri
from .sun import lighting, properties


def _settings(context):
    """The scene's world's world.sunlit, or raise WorldHdriError."""
    world = context.scene.world
    if world is None:
        raise world_hdri.WorldHdriError("scene '%s' has no world" % context.scene.name)
    return world.sunlit


def _strength(world, node, warnings):
    try:
        return world_hdri.map_scale(world, node)
    except world_hdri.UnevaluableWorld as error:
        warnings.append("%s; strength 1 used" % error)
        return 1.0


class SUNLIT_OT_analyze_world(bpy.types.Operator):
    """Find the sun and other bright sources in the world's HDRI (the
    original map when the world shows a residual), apply the mode's
    correction and show the read-outs: sources, fluxes, sun:sky ratio
    against its target, dynamic range, warnings. A second call with the
    same map and settings reuses the cached analysis"""

    bl_idname = "sunlit.analyze_world"
    bl_label = "Analyze World HDRI"
    bl_options = {"REGISTER"}

    def execute(self, context):
        try:
            settings = _settings(context)
            world = context.scene.world
            node = world_hdri.environment_node(world)
            warnings = []
            strength = _strength(world, node, warnings)
            mapping = world_hdri.world_mapping(node)
            warnings += list(mapping.warnings)
            rotation = lighting._azimuth(mapping)
            rec = extracted.record(node.image)
            if rec is None:
                source = {"image": node.image}
            elif rec["original_image"] is not None and extracted.TAG not in rec["original_image"]:
                source = {"image": rec["original_image"]}
            else:
                source = {"path": rec["original_path"]}
            result = lighting.panorama_lighting(settings, rotation, strength, extract=True,
                                                mapping=mapping, **source)
        except (world_hdri.WorldHdriError, native.SunlitError) as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        summary = dict(result.summary)
        summary["warnings"] = warnings + summary["warnings"]
        properties.store_readouts(settings, summary)
        for warning in summary["warnings"]:
            self.report({"WARNING"}, warning)
        self.report({"INFO"}, "%d source(s); %s (confidence %.2f); %s; sun:sky %.3g (target "
                    "%.3g); sun %.5g -> %.5g lx"
                    % (len(summary["sources"]), settings.scene_kind, settings.scene_confidence,
                       summary.get("verdict", ""),
                       settings.sun_sky_ratio, settings.target_ratio,
                       settings.sun_flux_measured, settings.sun_flux_corrected))
        return {"FINISHED"}


def _output_folder():
    if bpy.data.filepath:
        return bpy.path.abspath("//")
    return tempfile.gettempdir()


def _luminance(rgb):
    """Luminance of linear Rec. 709 RGB (ITU-R BT.709 primaries, the
    library's sunlit_luminance weights)."""
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]


def _world_direction(direction, rotation, frame):
    """A direction of the map in the world: through the full rotation
    `frame` (world = frame @ image) when the Mapping tilts the map, else
    the Z rotation `rotation` (degrees)."""
    if frame is None:
        return world_hdri.world_direction(direction, rotation)
    return tuple(sum(frame[i][k] * direction[k] for k in range(3)) for i in range(3))


def _add_lamp(scene, source, index, rotation, scale, token, frame=None):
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
    direction = Vector(_world_direction(source["direction"], rotation, frame))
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
    residual map and one Sun lamp per source carries the energy it held,
    times the mode's correction (Compensate, Reconstruct) when the map is
    daylight with a sun or Force Correction is on. On a world already
    extracted, start again from the original map"""

    bl_idname = "sunlit.extract_sun"
    bl_label = "Extract Sun"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        scene = context.scene
        # Everything that can fail happens before the scene is touched, so
        # a failure leaves the world as it was.
        warnings = []
        try:
            settings = _settings(context)
            node = world_hdri.environment_node(scene.world)
            previous = extracted.record(node.image)
            original = extracted.original_image(previous) if previous else node.image
            strength = world_hdri.map_scale(scene.world, node)
            mapping = world_hdri.world_mapping(node)
            if mapping.rotation is None:
                raise world_hdri.WorldHdriError(
                    "the world's vector nodes warp the panorama (scale that is not uniform "
                    "and positive, or a location a direction sees): a Sun lamp cannot stand "
                    "in for a source of a warped map; make the Mapping a rotation first")
            rotation = lighting._azimuth(mapping)
            frame = mapping.rotation if mapping.tilted else None
            image, label, path = lighting.open_panorama(settings, image=original)
            with image:
                with native.detect(image, **lighting.detection_overrides(settings)) as found:
                    sources = found.sources
                    if not sources:
                        self.report({"WARNING"}, "no bright source in %s" % label)
                        return {"CANCELLED"}
                    dark = [i + 1 for i, s in enumerate(sources)
                            if not _luminance(s["irradiance_rgb"]) > 0]
                    if dark:
                        # A lamp cannot emit negative light: the residual
                        # would lose energy no lamp gives back.
                        self.report({"WARNING"}, "source(s) %s of %s carry no positive energy; "
                                    "nothing extracted" % (dark, label))
                        return {"CANCELLED"}
                    correction, summary, warnings = lighting.correct_sources(
                        image, found, label, settings, rotation, frame)
                    # The lamps carry the corrected sources, exactly as the
                    # engine's parallel lights (sunlit_correct_scaled_sources):
                    # a map that is not daylight keeps its sources' own
                    # energy (scale 1) unless Force Correction is on, and
                    # its lamps still give the sharp, noise-free shadows.
                    sources = native.scaled_sources(found, correction)
                    with found.residual_image() as residual:
                        out = extracted.write_residual(residual, path or original.name,
                                                       _output_folder())
            residual_image = bpy.data.images.load(out, check_existing=False)
            if bpy.data.filepath and context.preferences.filepaths.use_relative_paths:
                # Beside the .blend file: relative, so the project can move.
                residual_image.filepath = bpy.path.relpath(out)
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
        extracted.tag_image(residual_image, token, path or "", original)
        added = [_add_lamp(scene, s, i, rotation, strength, token, frame)
                 for i, s in enumerate(sources)]
        node.image = residual_image
        settings.original_image = label
        summary = dict(summary, panorama=label)
        not_daylight = lighting.not_daylight_warning(summary, scene.world.name, label)
        if not_daylight:
            warnings.insert(0, not_daylight)
            # The lamps' energy is not what the mode promises: say why.
            self.report({"WARNING"}, not_daylight)
        summary["warnings"] = warnings
        properties.store_readouts(settings, summary)
        for warning in warnings:
            if "implausible" in warning:
                # A corrupted file's colour (a blue "sun") is not trusted: its
                # lamp is a daylight white of the same luminance
                # (docs/detection.md, Colour).
                self.report({"WARNING"}, warning)
        sun = next((s for s in sources if s["is_sun"]), sources[0])
        direction = _world_direction(sun["direction"], rotation, frame)
        self.report({"INFO"}, "%d lamp(s); %s %.1f deg up at azimuth %.1f; %s, mode %s, sun "
                    "x%.4g; residual %s"
                    % (len(added), "sun" if sun["is_sun"] else "brightest source",
                       *native.elevation_azimuth(direction), summary["scene_kind"],
                       settings.mode, correction, out))
        return {"FINISHED"}


class SUNLIT_OT_restore_world(bpy.types.Operator):
    """Put the original panorama back into the world and remove the lamps
    and residual image Extract Sun added (and nothing else)"""

    bl_idname = "sunlit.restore_world"
    bl_label = "Restore Original HDRI"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            settings = _settings(context)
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
        self.report({"INFO"}, "restored %s; removed %d lamp(s)"
                    % (rec["original_path"] or "image '%s'" % original.name, removed))
        return {"FINISHED"}


class SUNLIT_OT_apply_fitted_azimuth(bpy.types.Operator):
    """Turn the world's panorama to the HDRI azimuth the reconstruction
    fitted (the Mapping node's Z rotation; one is added when there is
    none), so that the world's north is true north and the sun stands
    where the model puts it for the place and time"""

    bl_idname = "sunlit.apply_fitted_azimuth"
    bl_label = "Turn World to Fitted Azimuth"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            settings = _settings(context)
            if not settings.fitted_time or settings.analysed_mode != "RECONSTRUCT":
                raise world_hdri.WorldHdriError("no fitted azimuth: analyse with mode "
                                                "Reconstruct first")
            world = context.scene.world
            node = world_hdri.environment_node(world)
            world_hdri.set_rotation_z_deg(world, node, settings.fitted_azimuth)
        except world_hdri.WorldHdriError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        # The panorama's azimuth is now the Mapping node's.
        settings.hdri_azimuth_mode = "MAPPING"
        if world_hdri.world_mapping(node).tilted:
            self.report({"WARNING"}, "the Mapping of world '%s' also turns the panorama about "
                        "X or Y (kept as it was): only its Z rotation was set, and the world's "
                        "north follows the fitted azimuth only as far as the tilt allows"
                        % world.name)
        self.report({"INFO"}, "world '%s' turned to %.3f deg" % (world.name,
                                                                 settings.fitted_azimuth))
        return {"FINISHED"}


class SUNLIT_OT_use_sky_pixel(bpy.types.Operator):
    """Calibrate the reconstruction on this suggested open-sky pixel"""

    bl_idname = "sunlit.use_sky_pixel"
    bl_label = "Use Sky Pixel"
    bl_options = {"REGISTER", "UNDO"}

    index: IntProperty(name="Index", min=0, description="Which suggested pixel (0: the best)")

    def execute(self, context):
        try:
            settings = _settings(context)
        except world_hdri.WorldHdriError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        if self.index >= len(settings.suggested_pixels):
            self.report({"ERROR"}, "no suggested sky pixel %d (%d suggested; run Analyze World "
                        "HDRI first)" % (self.index, len(settings.suggested_pixels)))
            return {"CANCELLED"}
        pixel = settings.suggested_pixels[self.index]
        settings.sky_pixel = (pixel.u, pixel.v)
        settings.sky_pixel_mode = "PIXEL"
        return {"FINISHED"}


def _image_editor_at(screen, x, y):
    """The Image Editor's main region under window coordinates (x, y) and
    the size of the image it shows, or None."""
    for area in screen.areas:
        if area.type != "IMAGE_EDITOR" or area.spaces.active.image is None:
            continue
        for region in area.regions:
            if region.type == "WINDOW" and region.x <= x < region.x + region.width \
                    and region.y <= y < region.y + region.height:
                return region, tuple(area.spaces.active.image.size)
    return None


class SUNLIT_OT_pick_sky_pixel(bpy.types.Operator):
    """Set the reconstruction's sky pixel: click the open sky in an Image
    Editor showing the panorama (Esc or right click cancels). From a
    script, give u and v"""

    bl_idname = "sunlit.pick_sky_pixel"
    bl_label = "Pick Sky Pixel"
    bl_options = {"REGISTER", "UNDO"}

    u: FloatProperty(name="u", default=-1.0, min=-1.0, max=1.0,
                     description="Column, 0 at the left edge, 1 at the right")
    v: FloatProperty(name="v", default=-1.0, min=-1.0, max=1.0,
                     description="Row, 0 at the top edge, 1 at the bottom")

    def execute(self, context):
        if not (0.0 <= self.u <= 1.0 and 0.0 <= self.v <= 1.0):
            self.report({"ERROR"}, "sky pixel (%.4f, %.4f) is outside [0, 1]; click in an "
                        "Image Editor or give u and v" % (self.u, self.v))
            return {"CANCELLED"}
        try:
            settings = _settings(context)
        except world_hdri.WorldHdriError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        settings.sky_pixel = (self.u, self.v)
        settings.sky_pixel_mode = "PIXEL"
        self.report({"INFO"}, "sky pixel (%.4f, %.4f)" % (self.u, self.v))
        return {"FINISHED"}

    def invoke(self, context, event):
        if context.window is None or not any(
                a.type == "IMAGE_EDITOR" for a in context.window.screen.areas):
            self.report({"ERROR"}, "open an Image Editor showing the panorama, then pick")
            return {"CANCELLED"}
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set("Click the open sky in the Image Editor; "
                                          "Esc cancels")
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type in {"ESC", "RIGHTMOUSE"}:
            context.workspace.status_text_set(None)
            return {"CANCELLED"}
        if event.type != "LEFTMOUSE" or event.value != "PRESS":
            return {"PASS_THROUGH"}
        found = _image_editor_at(context.window.screen, event.mouse_x, event.mouse_y)
        if found is None:
            return {"PASS_THROUGH"}
        region, (width, height) = found
        # The centre of the screen pixel clicked (region coordinates count
        # whole pixels from the region's corner): the image pixel seen there.
        x, y = region.view2d.region_to_view(event.mouse_x - region.x + 0.5,
                                            event.mouse_y - region.y + 0.5)
        uv = lighting.uv_from_image_editor(x, y, width, height)
        if uv is None:
            self.report({"WARNING"}, "the click is outside the image")
            return {"RUNNING_MODAL"}
        context.workspace.status_text_set(None)
        self.u, self.v = uv
        return self.execute(context)


_classes = (SUNLIT_OT_analyze_world, SUNLIT_OT_extract_sun, SUNLIT_OT_restore_world,
            SUNLIT_OT_apply_fitted_azimuth, SUNLIT_OT_use_sky_pixel, SUNLIT_OT_pick_sky_pixel)

register, unregister = bpy.utils.register_classes_factory(_classes)
