"""The world's lighting pipeline: from a Blender world to a native
Environment (docs/addon.md, "World settings").

    panorama (a file, or a packed / generated image's pixels)
      -> detection (paper section 2) and analysis (section 3)
      -> the mode's correction (section 4): none, compensation to a
         sun:sky ratio, or reconstruction from the place and time
      -> native.Environment: the residual map, the parallel lights scaled
         by the correction, the Mapping node's Z rotation, the world's
         strength

exactly as `sunlit correct` and `sunlit probe` run it (native/cli/
correct_options.c, cmd_probe.c): the lights are the extraction's sources
times the correction's scale (Environment's source_scale), the residual map
unscaled. Everything is computed by the library; this module reads Blender
data and keeps the results.

Results are cached per panorama (a file's path, size and modification time;
a packed image's name and a checksum of its packed file; a generated or
edited image's name and a checksum of its pixels) and every parameter, so a
second render or a redraw analyses nothing."""

import collections
import contextlib
import datetime
import math
import os
import threading
import zlib

import bpy
import numpy as np

from .. import compat, extracted, native, world_hdri

# Two entries: the world being rendered and the one before it (a toggled
# setting). An entry holds a copy of the map (about 40 bytes per pixel with
# the sampler), so the cache stays small.
CACHE_SIZE = 2
_cache = collections.OrderedDict()
_analyses = 0
# Corrections (the mode's compensation or reconstruction and the sky
# advice, correct_sources) computed here, and the analyses taken from a
# farm job's shared analysis instead (sunlit.farm.analysis): full cache key
# -> (scale, summary, warnings, sources, regions), regions one array of
# pixel indices per source. _recorder, when a list, receives (full key,
# scale, summary, warnings, sources, regions) of every extraction built.
_corrections = 0
_shared = {}
_recorder = None
# A final render runs on its own thread while the viewport may ask on the
# main one: one analysis at a time, and the second asker gets its result.
_lock = threading.RLock()


class CorrectionError(world_hdri.WorldHdriError):
    """The mode's correction cannot be computed for this world (an invalid
    date, a sun the model never reaches, a sky pixel refused, ...)."""


class WorldLighting:
    """What a world lights a scene with.

    environment: a native.Environment for Scene.set_environment, or None
    when the world gives no light the library can represent. It belongs to
    the cache (other renders reuse it): do not close it.
    summary: a dict of what was found and applied (its keys: docs/addon.md,
    "The world's lighting").
    warnings: list of str, each naming the world or file."""

    def __init__(self, environment, summary, warnings):
        self.environment = environment
        self.summary = summary
        self.warnings = warnings


def analysis_count():
    """How many analyses (detections) this module ran since Blender
    started: the cache's tests count them. An extraction rebuilt from a
    farm job's shared analysis is not one."""
    return _analyses


def correction_count():
    """How many corrections (correct_sources: the analysis report, the
    mode's compensation or reconstruction, the sky advice) this module
    computed; one taken from a shared analysis is not counted."""
    return _corrections


def clear_cache():
    with _lock:
        _cache.clear()


# ---- what the world shows --------------------------------------------------------

def _environment_nodes(world):
    """The world's Environment Texture nodes (the world uses nodes)."""
    return [n for n in world.node_tree.nodes if n.type == "TEX_ENVIRONMENT"]


def _uniform(world, reason):
    """The world's uniform colour x strength as a 1 x 1 map, or None with a
    warning when the colour cannot be evaluated (a sky texture, ...)."""
    colour, strength, warning = None, 1.0, None
    if not compat.world_uses_nodes(world):
        colour = tuple(world.color)
    else:
        outputs = [n for n in world.node_tree.nodes
                   if n.type == "OUTPUT_WORLD" and n.is_active_output]
        links = outputs[0].inputs["Surface"].links if outputs else ()
        node = links[0].from_node if links else None
        if node is None:
            colour = (0.0, 0.0, 0.0)  # no shader at the output: Cycles renders black
        elif node.type == "BACKGROUND" and not node.inputs["Color"].links:
            colour = tuple(node.inputs["Color"].default_value)[:3]
            try:
                strength = world_hdri.constant(node.inputs["Strength"],
                                               "the Strength of Background '%s'" % node.name)
            except world_hdri.WorldHdriError as error:
                warning = "%s; strength 1 used" % error
        else:
            warning = ("world '%s' %s and its Surface comes from '%s' (%s), which the add-on "
                       "cannot evaluate: the world gives no light" % (world.name, reason,
                                                                     node.name, node.type))
    summary = {"panorama": None, "mode": "UNIFORM", "sources": []}
    if colour is None:
        return WorldLighting(None, summary, [warning])
    pixel = np.array(colour[:3], dtype=np.float32).reshape(1, 1, 3)
    with native.image_from_buffer(pixel) as image:
        environment = native.Environment.create(image, None, strength=max(strength, 0.0))
    summary.update(colour=list(map(float, colour[:3])), strength=strength)
    return WorldLighting(environment, summary, [warning] if warning else [])


def _file_key(image):
    path = bpy.path.abspath(image.filepath, library=image.library)
    if path and os.path.isdir(path):
        raise world_hdri.WorldHdriError(
            "the HDRI file of image '%s' is a folder, not a file: %s" % (image.name, path))
    if not path or not os.path.isfile(path):
        raise world_hdri.WorldHdriError(
            "the HDRI file of image '%s' is missing: %s" % (image.name, path or "(no path)"))
    stat = os.stat(path)
    return path, ("file", os.path.realpath(path), stat.st_size, stat.st_mtime_ns)


def _pixels(image):
    """A packed or generated image's pixels as H x W x 4 float32, rows
    bottom first (Blender's order), linear."""
    width, height = image.size
    if width == 0 or height == 0:
        raise world_hdri.WorldHdriError("image '%s' has no pixels (its packed data could not "
                                        "be read)" % image.name)
    flat = np.empty(width * height * 4, dtype=np.float32)
    image.pixels.foreach_get(flat)
    rgba = flat.reshape(height, width, 4)
    if not compat.image_pixels_are_linear(image):
        # The sRGB transfer function (IEC 61966-2-1), inverted: byte images
        # hold encoded values.
        rgb = rgba[:, :, :3]
        rgba[:, :, :3] = np.where(rgb <= 0.04045, rgb / 12.92,
                                  ((rgb + 0.055) / 1.055) ** 2.4)
    return rgba


def _pixels_key(image):
    """The cache key of a packed or generated image, and its pixels when
    reading them was needed for the key (else None: read on analysis).

    A packed image that Blender has not changed since it was packed is
    keyed by a checksum of its packed file (12 MB for a 4096 x 2048 EXR:
    about 30 ms), not of its decoded pixels (128 MB: about 0.3 s), so a
    redraw stays quick; any other image by a checksum of its pixels.
    CRC-32 (zlib) detects changes; nothing here is adversarial."""
    meaning = (image.name, tuple(image.size), image.colorspace_settings.name,
               bool(image.is_float))
    packed = image.packed_file
    if packed is not None and not image.is_dirty:
        return ("packed",) + meaning + (packed.size, zlib.crc32(packed.data)), None
    rgba = _pixels(image)
    return ("pixels",) + meaning + (zlib.crc32(memoryview(rgba).cast("B")),), rgba


# ---- parameters -------------------------------------------------------------------

def detection_overrides(settings):
    """world.sunlit's detection parameters as native.detect takes them."""
    return {"t1_factor": settings.t1_factor, "t3_factor": settings.t3_factor,
            "radius_deg": settings.radius_deg, "fill": settings.fill.lower()}


def _place(settings):
    """(latitude, longitude, elevation_m, place dict or None)."""
    if settings.location == "PLACE":
        if not settings.place:
            raise CorrectionError("reconstruction needs a place (or coordinates)")
        try:
            place = native.find_location(settings.place)
        except native.SunlitError as error:
            raise CorrectionError("unknown place '%s': %s" % (settings.place, error)) from error
        return place["latitude_deg"], place["longitude_deg"], place["elevation_m"], place
    return settings.latitude, settings.longitude, settings.elevation_m, None


def _clock(settings):
    """(year, month, day, hour, minute, second) of the date and time fields."""
    try:
        date = datetime.date.fromisoformat(settings.date.strip())
    except ValueError as error:
        raise CorrectionError("date '%s' is not YYYY-MM-DD (%s)" % (settings.date, error)) \
            from error
    parts = settings.time.strip().split(":")
    try:
        if not 2 <= len(parts) <= 3:
            raise ValueError("expected HH:MM or HH:MM:SS")
        hour, minute = int(parts[0]), int(parts[1])
        second = float(parts[2]) if len(parts) == 3 else 0.0
        if not (0 <= hour < 24 and 0 <= minute < 60 and 0.0 <= second < 60.0):
            raise ValueError("out of range")
    except ValueError as error:
        raise CorrectionError("time '%s' is not HH:MM[:SS] (%s)" % (settings.time, error)) \
            from error
    return date.year, date.month, date.day, hour, minute, second


def _offset_text(hours):
    sign = "-" if hours < 0 else "+"
    minutes = int(round(abs(hours) * 60.0))
    return "%s%02d:%02d" % (sign, minutes // 60, minutes % 60)


def reconstruction_inputs(settings, mapping_rotation_deg):
    """The reconstruction's place and time as `sunlit correct` takes them:
    a dict with time (ISO 8601 with its offset), latitude_deg,
    longitude_deg, elevation_m, hdri_azimuth_deg, fit, cie_type,
    sky_pixel (None: auto), offset_note."""
    latitude, longitude, elevation, place = _place(settings)
    year, month, day, hour, minute, second = _clock(settings)
    if settings.utc_offset_mode == "VALUE":
        offset, note = settings.utc_offset, "as given"
    elif place is None:
        raise CorrectionError("UTC offset 'Auto' needs a named place (its time zone); with "
                              "coordinates give the offset")
    elif place.get("time_zone"):
        try:
            zone = native.time_zone_localize(place["time_zone"], year, month, day, hour,
                                             minute, second)
            offset = zone["utc_offset_hours"]
            note = "%s %s" % (place["time_zone"], zone["abbreviation"])
        except native.SunlitError:
            # The zone's rules cannot be read here: the place's standard
            # offset, as the CLI does (place_options.c).
            offset, note = place["utc_offset_hours"], "standard time"
    else:
        offset, note = place["utc_offset_hours"], "standard time"
    time = "%04d-%02d-%02dT%02d:%02d:%06.3f%s" % (year, month, day, hour, minute, second,
                                                 _offset_text(offset))
    azimuth = (mapping_rotation_deg if settings.hdri_azimuth_mode == "MAPPING"
               else settings.hdri_azimuth)
    cie_type = 0 if settings.sky_type == "AUTO" else int(settings.sky_type.split("_")[1])
    pixel = (None if settings.sky_pixel_mode == "AUTO"
             else (float(settings.sky_pixel[0]), float(settings.sky_pixel[1])))
    return {"time": time, "latitude_deg": latitude, "longitude_deg": longitude,
            "elevation_m": elevation, "hdri_azimuth_deg": azimuth, "fit": settings.fit,
            "cie_type": cie_type, "sky_pixel": pixel, "offset_note": note,
            "utc_offset_hours": offset}


def _parameters(settings, rotation, extract):
    """Everything the result depends on besides the pixels, hashable."""
    values = [extract, settings.nits_per_unit, tuple(sorted(detection_overrides(settings).items()))]
    if extract:
        values += [settings.mode, settings.compensation_ratio, settings.force_correction]
        if settings.mode == "RECONSTRUCT":
            inputs = reconstruction_inputs(settings, rotation)
            values.append(tuple(sorted((k, v) for k, v in inputs.items())))
    return tuple(values)


# ---- the analysis -----------------------------------------------------------------

def _world_source(source, rotation, scale, lux_per_unit, frame=None):
    """A source for the read-outs, in the world frame. lux_per_unit turns
    the source's illuminance, measured at the map's nits per unit, into lux
    at the calibrated one after a reconstruction (as `sunlit correct
    --lights` reports it), 1 otherwise. frame: the world's full rotation
    (world = frame @ image direction) when it is more than the Z rotation
    `rotation`."""
    if frame is not None:
        d = source["direction"]
        direction = tuple(sum(frame[i][k] * d[k] for k in range(3)) for i in range(3))
    else:
        direction = world_hdri.world_direction(source["direction"], rotation)
    elevation, azimuth = native.elevation_azimuth(direction)
    flux = source["illuminance_normal"] * lux_per_unit
    return {"direction": list(direction), "elevation_deg": elevation, "azimuth_deg": azimuth,
            "angular_size_deg": 2.0 * source["disc_radius_deg"],
            "flux_lx": flux, "flux_corrected_lx": flux * scale,
            "clipped": source["clipped"], "is_sun": source["is_sun"],
            "colour_plausible": source["colour_plausible"]}


def _sky_advice(image, found, sun, cie_type):
    """The best CIE type and the suggested sky pixels for the sun (image
    frame), as `sunlit correct` adds them; empty when the sky has too few
    open pixels."""
    try:
        fit = native.fit_sky_type(image, found, sun["elevation_deg"], sun["azimuth_deg"])
        best = fit["best_type"]
        pixels = native.suggest_sky_pixels(image, found, cie_type or best,
                                           sun["elevation_deg"], sun["azimuth_deg"],
                                           capacity=5)
    except native.SunlitError:
        return None, []
    return best, pixels


def _warning_lines(label, names, text):
    lines = []
    for name in names:
        try:
            lines.append("%s: %s: %s" % (label, name, text(name)))
        except KeyError:
            lines.append("%s: %s" % (label, name))
    return lines


# world.sunlit's Ratio items as native.compensate takes them.
_RATIOS = {"FITTED": "fitted", "IES": "ies", "FIXED_4": 4.0}


# The kinds the corrections apply to (a twilight while its disc is up).
DAYLIGHT_KINDS = ("daylight_sun", "twilight")


def not_daylight_warning(summary, world_name, label):
    """The line saying that the mode's correction met a panorama that is not
    daylight with a sun (the library's not_daylight), naming the world and
    the file; None when it did not. Made for each caller rather than kept
    in the cache: two worlds with the same map share its analysis but not
    their names."""
    if not summary.get("not_daylight"):
        return None
    head = "world '%s': %s is %s (confidence %.2f)" % (
        world_name, label, summary["scene_kind"], summary["scene_confidence"])
    if summary.get("force_correction") and summary["scale"] != 1.0:
        return ("%s: Force Correction scaled its sources all the same, x%.4g (not_daylight)"
                % (head, summary["scale"]))
    if summary.get("force_correction"):
        # Forced, yet the target itself asked for nothing: an overcast
        # fitted sky has no direct-sun target (no_sun_target), or the
        # sources already meet the target.
        if summary.get("target_ratio") in (None, 0.0):
            why = ("its sky fits an overcast CIE type, which has no direct-sun target "
                   "(no_sun_target); set Ratio to IES clear sky or Fixed 4:1 to aim at a "
                   "clear sky's")
        else:
            why = "its sources already meet the target ratio"
        return ("%s: Force Correction is on, but the correction asked for no scale: %s; the "
                "sun was left as measured (not_daylight)" % (head, why))
    return ("%s: the sun was left as measured (not_daylight); tick Force Correction to scale "
            "it anyway" % head)


def _sun_position_line(label, rec):
    """The sun_position_mismatch warning with what it compares: the model
    sun at the given time and HDRI azimuth against the map's sun turned by
    that azimuth, and what the fit changed."""
    given = rec["given"]
    line = ("%s: sun_position_mismatch: at %s with HDRI azimuth %.2f° the model sun stands "
            "%.1f° up at azimuth %.1f°, the map's sun %.1f° up at azimuth %.1f°: %.1f° apart"
            % (label, rec["time"], given["hdri_azimuth_deg"], given["model_elevation_deg"],
               given["model_azimuth_deg"], given["detected_elevation_deg"],
               given["detected_azimuth_world_deg"], rec["sun_position_mismatch_deg"]))
    if rec["fit"]:
        return line + ("; the fit moved the time by %+.1f min to %s and the HDRI azimuth to "
                       "%.2f°, leaving %.2f°" % (rec["time_shift_minutes"], rec["fitted_time"],
                                                 rec["hdri_azimuth_deg"],
                                                 rec["fit_residual_deg"]))
    return line + ("; check the place, date, time and HDRI azimuth, or tick Fit time and "
                   "azimuth")


def correct_sources(image, found, label, settings, rotation, frame=None):
    """Apply world.sunlit's mode to a detection, as `sunlit correct` does:
    (scale, summary, warnings). scale multiplies every source's energy
    (1 for OFF, when nothing was found, and when the library finds the map
    is not daylight with a sun and Force Correction is off). The summary
    also holds what the read-outs show in every mode: the kind of
    panorama, the sun:sky ratio and its target, the sun's measured and
    corrected flux (E_n, lux), the dynamic range, the suggested sky pixels.
    The not_daylight warning is not among the warnings: the caller adds
    not_daylight_warning's line, which names its world. Raises
    CorrectionError when the reconstruction cannot be computed."""
    analysis = native.analyze(image, found)
    # The corrections classify the map themselves and follow the result;
    # this reports what they saw, in every mode.
    scene = native.classify(image, found)
    sources = found.sources
    # sun_underestimated compares the sources with a daylight sky's sun:
    # said of a lamp it is wrong (the library's classification; `sunlit
    # analyze` leaves it out the same way).
    said = [name for name in analysis["warnings"]
            if name != "sun_underestimated" or scene["kind"] in DAYLIGHT_KINDS]
    warnings = _warning_lines(label, said, native.analysis_warning_text)
    summary = {"mode": settings.mode, "verdict": analysis["verdict"],
               "dynamic_range": analysis["dynamic_range"],
               "sun_sky_ratio": analysis["sun_sky_ratio"],
               "nits_per_unit": image.nits_per_unit, "nits_source": image.nits_source,
               "scene_kind": scene["kind"], "scene_confidence": scene["confidence"],
               "scene_evidence": list(scene["evidence"]),
               "force_correction": settings.force_correction, "not_daylight": False,
               "scale": 1.0, "scale_asked": 1.0,
               "sun_flux_measured_lx": 0.0, "sun_flux_corrected_lx": 0.0,
               "target_ratio": None, "suggested_sky_pixels": [], "best_sky_type": None,
               "sources": []}
    if not sources:
        warnings.append("%s: no bright source found; the map lights the scene as it is"
                        % label)
        return 1.0, summary, warnings
    # The compensation's ratios and its choice of the sun, in every mode (the
    # read-outs compare the ratio with its target); applied in COMPENSATE.
    compensation = native.compensate(image, found, ratio=_RATIOS[settings.compensation_ratio],
                                     force=settings.force_correction)
    sun = sources[compensation["sun_index"]]
    summary.update(target_ratio=compensation["target_ratio"],
                   ies_ratio=compensation["ies_ratio"], sun_index=compensation["sun_index"],
                   sky_cie_type=compensation["sky_cie_type"],
                   sky_ratio=compensation["sky_ratio"])
    scale, lux_per_unit = 1.0, 1.0
    measured = corrected = compensation["sun_flux_measured_lx"]
    applied = []  # the warnings of the correction applied
    if settings.mode == "COMPENSATE":
        scale = compensation["scale"]
        corrected = compensation["sun_flux_corrected_lx"]
        summary["already_met"] = compensation["already_met"]
        summary["scale_asked"] = compensation["scale_asked"]
        applied = compensation["warnings"]
    elif settings.mode == "RECONSTRUCT":
        inputs = reconstruction_inputs(settings, rotation)
        try:
            result = native.reconstruct(
                image, found, inputs["time"], inputs["latitude_deg"], inputs["longitude_deg"],
                sky_pixel=inputs["sky_pixel"], hdri_azimuth_deg=inputs["hdri_azimuth_deg"],
                fit=inputs["fit"], cie_type=inputs["cie_type"],
                elevation_m=inputs["elevation_m"], force=settings.force_correction)
            # The model sun at the given time and azimuth (the fit's answer
            # is after it moved them): what the mismatch compares.
            given = native.fit_sun(sources[result["sun_index"]]["direction"], inputs["time"],
                                   inputs["latitude_deg"], inputs["longitude_deg"],
                                   hdri_azimuth_deg=inputs["hdri_azimuth_deg"], fit=False,
                                   elevation_m=inputs["elevation_m"])
        except native.SunlitError as error:
            raise CorrectionError("%s: reconstruction failed: %s" % (label, error)) from error
        scale = result["scale"]
        if result["nits_per_unit_before"] > 0.0:
            lux_per_unit = result["nits_per_unit"] / result["nits_per_unit_before"]
        measured = result["sun_flux_measured_lx"]
        corrected = result["sun_flux_corrected_lx"]
        summary["scale_asked"] = result["scale_model"]
        fit = result["fit"]
        summary["reconstruction"] = {
            "time": inputs["time"], "utc_offset_hours": inputs["utc_offset_hours"],
            "utc_offset_note": inputs["offset_note"], "fit": inputs["fit"],
            "fitted_time": fit["time_iso"], "time_shift_minutes": fit["time_shift_minutes"],
            "hdri_azimuth_deg": fit["hdri_azimuth_deg"], "fit_residual_deg": fit["residual_deg"],
            "model_sun_elevation_deg": fit["model_elevation_deg"],
            "model_sun_azimuth_deg": fit["model_azimuth_deg"],
            "sun_position_mismatch_deg": result["sun_position_mismatch_deg"],
            "given": {key: given[key] for key in (
                "hdri_azimuth_deg", "model_elevation_deg", "model_azimuth_deg",
                "detected_elevation_deg", "detected_azimuth_world_deg")},
            "sky_type": result["cie_type"], "sky_pixel": [result["sky_u"], result["sky_v"]],
            "nits_per_unit": result["nits_per_unit"],
            "nits_per_unit_before": result["nits_per_unit_before"]}
        # The model's own sun:sky ratio: the IES sun over the IES sky.
        if result["sky_illuminance_h_model_lx"] > 0.0:
            summary["target_ratio"] = (result["sun_illuminance_h_corrected_lx"]
                                       / result["sky_illuminance_h_model_lx"])
        applied = result["warnings"]
        if "sun_position_mismatch" in applied:
            warnings.append(_sun_position_line(label, summary["reconstruction"]))
    summary["not_daylight"] = "not_daylight" in applied
    warnings += _warning_lines(label, [name for name in applied if name not in
                                       ("not_daylight", "sun_position_mismatch")],
                               native.correction_warning_text)
    # The sky advice `sunlit correct` prints, for the sun in the image frame.
    sky_type = summary.get("reconstruction", {}).get("sky_type", 0)
    best, pixels = _sky_advice(image, found, sun, sky_type)
    untrusted = [i + 1 for i, s in enumerate(sources) if not s["colour_plausible"]]
    if untrusted:
        warnings.append("%s: source(s) %s: colour implausible for daylight or a lamp, lit in "
                        "daylight white" % (label, untrusted))
    summary.update(sources=[_world_source(s, rotation, scale, lux_per_unit, frame)
                            for s in sources],
                   scale=scale,
                   sun_flux_measured_lx=measured, sun_flux_corrected_lx=corrected,
                   best_sky_type=best, suggested_sky_pixels=pixels)
    return scale, summary, warnings


def _environment_frame(mapping, rotation):
    """(keyword arguments of native.Environment.create for the map's frame,
    the full rotation for the read-outs or None)."""
    if mapping is None:
        return {"hdri_rotation_deg": rotation}, None
    interpolation = {"interpolation": mapping.interpolation}
    if mapping.rotation is None:  # resampled into the world frame already
        return dict(interpolation, rotation=world_hdri.IDENTITY), world_hdri.IDENTITY
    return dict(interpolation, rotation=mapping.rotation), mapping.rotation


def _build(image, label, settings, rotation, strength, extract, residual_shown, full_key=None,
           mapping=None):
    """(environment, summary, warnings) of a loaded panorama. With a shared
    analysis for full_key (sunlit.farm.analysis), nothing is analysed: the
    extraction is rebuilt from the saved sources and regions
    (native.rebuild_extraction, equal to the detection's bit for bit) and
    the saved correction is used."""
    global _analyses, _corrections
    if residual_shown or not extract:
        summary = {"mode": "NONE", "sources": [], "scale": 1.0}
        warnings = []
        if residual_shown:
            summary["residual_of_extract_sun"] = True
            warnings.append("%s is the residual of Extract Sun: its Sun lamps carry the sources, "
                            "so the map lights the scene as it is" % label)
        frame_args, _ = _environment_frame(mapping, rotation)
        environment = native.Environment.create(image, None, strength=strength, **frame_args)
        return environment, summary, warnings
    shared = _shared.get(full_key) if full_key is not None else None
    if shared is not None:
        scale, summary, warnings, saved_sources, saved_regions = shared
        summary, warnings = _copy(summary), list(warnings)
        try:
            found = native.rebuild_extraction(image, saved_sources, saved_regions,
                                              **detection_overrides(settings))
        except native.SunlitError as error:
            raise CorrectionError("%s: the shared analysis does not fit this map: %s"
                                  % (label, error)) from error
    else:
        _analyses += 1
        found = native.detect(image, **detection_overrides(settings))
    with found:
        sources = found.sources
        if shared is None:
            _corrections += 1
            _, frame = _environment_frame(mapping, rotation)
            scale, summary, warnings = correct_sources(image, found, label, settings, rotation,
                                                       frame)
        frame_args, _ = _environment_frame(mapping, rotation)
        environment = native.Environment.create(image, found, strength=strength,
                                                use_extraction=True, source_scale=scale,
                                                **frame_args)
        if _recorder is not None:
            regions = [found.region(i) for i in range(len(sources))]
            _recorder.append((full_key, scale, _copy(summary), list(warnings), sources, regions))
    return environment, summary, warnings


def _copy(value):
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy(v) for v in value]
    return value


def world_lighting(world, *, report=None):
    """The world's lighting (module docstring) as a WorldLighting.

    Raises world_hdri.WorldHdriError naming the file when the HDRI file is
    missing, and CorrectionError (a WorldHdriError) when the mode's
    correction cannot be computed. A world without nodes or without an
    Environment Texture lights the scene with its uniform colour x strength
    (environment None when that colour cannot be evaluated). report: an
    optional callable(type_set, message) such as RenderEngine.report; it
    gets the warnings on every call and one INFO line per analysis."""
    def tell(level, message):
        if report is not None:
            report({level}, message)

    if world is None:
        lighting = WorldLighting(None, {"panorama": None, "mode": "NONE", "sources": []},
                                 ["the scene has no world: no environment light"])
    elif not compat.world_uses_nodes(world):
        lighting = _uniform(world, "does not use nodes")
    elif not _environment_nodes(world):
        lighting = _uniform(world, "has no Environment Texture")
    else:
        lighting = _world_panorama(world, tell)
    for warning in lighting.warnings:
        tell("WARNING", warning)
    return lighting


def _world_panorama(world, tell):
    node = _environment_nodes(world)[0]
    if node.image is None:
        return WorldLighting(None, {"panorama": None, "mode": "NONE", "sources": []},
                             ["the Environment Texture of world '%s' has no image: no "
                              "environment light" % world.name])
    if node.projection != "EQUIRECTANGULAR":
        raise world_hdri.WorldHdriError("the Environment Texture of world '%s' is not "
                                        "equirectangular (%s)" % (world.name, node.projection))
    warnings = []
    try:
        strength = world_hdri.map_scale(world, node)
    except world_hdri.UnevaluableWorld as error:
        strength = 1.0
        warnings.append("%s; strength 1 used" % error)
    mapping = world_hdri.world_mapping(node)
    warnings += list(mapping.warnings)
    if mapping.rotation is None:
        warnings.append("the world's vector nodes warp the panorama (scale that is not "
                        "uniform and positive, or a location a direction sees): Sunlit "
                        "resamples it into the world frame; the HDRI azimuth tools do not "
                        "apply")
    elif mapping.tilted and world.sunlit.extract and world.sunlit.mode == "RECONSTRUCT":
        warnings.append("the world's Mapping tilts the panorama (X/Y rotation): the "
                        "reconstruction takes the map's own horizon as level and its Z "
                        "rotation as the HDRI azimuth")
    lighting = panorama_lighting(world.sunlit, _azimuth(mapping), strength,
                                 image=node.image,
                                 residual_shown=extracted.record(node.image) is not None,
                                 tell=tell, mapping=mapping)
    lighting.warnings[:0] = warnings
    lighting.summary["warnings"] = list(lighting.warnings)
    return lighting


def _locate(image, path):
    """(cache key, label, file path or None, pixels or None) of a Blender
    image data-block or a file path; pixels: (image, its pixels or None)."""
    if image is not None and not (image.source == "FILE" and image.packed_file is None):
        key, rgba = _pixels_key(image)
        return key, "image '%s'" % image.name, None, (image, rgba)
    if image is not None:
        path, key = _file_key(image)
        return key, path, path, None
    if os.path.isdir(path):
        raise world_hdri.WorldHdriError("the HDRI file is a folder, not a file: %s" % path)
    if not os.path.isfile(path):
        raise world_hdri.WorldHdriError("the HDRI file is missing: %s" % path)
    stat = os.stat(path)
    return ("file", os.path.realpath(path), stat.st_size, stat.st_mtime_ns), path, path, None


def _load(path, pixels, label, settings):
    """A native Image of a file (path) or of a Blender image's pixels
    (pixels: (image, its pixels or None to read them now))."""
    try:
        if pixels is None:
            loaded = native.Image.load(path)
        else:
            image, rgba = pixels
            rgba = _pixels(image) if rgba is None else rgba
            # Blender stores the bottom row first; the library the top row.
            loaded = native.image_from_buffer(rgba, flip_vertical=True)
    except native.SunlitError as error:
        raise world_hdri.WorldHdriError("cannot read %s: %s" % (label, error)) from error
    if settings.nits_per_unit > 0.0:
        loaded.nits_per_unit = settings.nits_per_unit
    return loaded


def open_panorama(settings, image=None, path=None):
    """(native.Image, label, file path or None) of a Blender image or a
    file, with world.sunlit's nits per unit; the caller closes the image.
    Raises world_hdri.WorldHdriError for a missing or unreadable file."""
    _, label, path, pixels = _locate(image, path)
    return _load(path, pixels, label, settings), label, path


def _azimuth(mapping):
    """The HDRI azimuth (degrees) the correction and the read-outs use: the
    Z rotation of a level rotation read off the matrix (world = Rz(-theta)
    image), the Mapping's Z rotation of a tilted one, 0 for a resampled
    map (its directions are the world's)."""
    if mapping.rotation is None:
        return 0.0
    if not mapping.tilted:
        r = mapping.rotation
        return math.degrees(math.atan2(r[0][1], r[0][0]))
    return mapping.azimuth_deg


def panorama_lighting(settings, rotation, strength, *, image=None, path=None, extract=None,
                      residual_shown=False, tell=None, mapping=None):
    """The lighting of one panorama, a Blender image data-block (`image`)
    or a file (`path`), under world.sunlit `settings`, through the cache.
    extract None: settings.extract. The Analyze operator calls it with the
    original map behind a residual and extract=True. mapping: the world's
    world_hdri.WorldMapping (its full rotation, resampling and
    interpolation); None: the Z rotation `rotation` alone, Closest."""
    extract = settings.extract if extract is None else extract
    key, label, path, pixels = _locate(image, path)
    full_key = (key, _parameters(settings, rotation, extract), rotation, strength,
                residual_shown, mapping[:5] if mapping is not None else None)
    with _lock:
        return _cached_lighting(full_key, label, path, pixels, settings, rotation, strength,
                                extract, residual_shown, tell, mapping)


# A resampled map is this wide at least (docs/rendering.md, "Mappings that
# are not rotations"): 2048 x 1024 is 24 MiB of float RGB.
REMAP_MIN_WIDTH = 2048


def _world_frame(loaded, label, mapping):
    """The map in the frame the environment is built in: `loaded` itself
    (the caller closes it), or, under a warp no rotation gives, a new image
    resampled into the world frame (docs/rendering.md, "Mappings that are
    not rotations"), on which detection and the sampler then run."""
    if mapping is None or mapping.rotation is not None:
        return contextlib.nullcontext(loaded)
    # At least REMAP_MIN_WIDTH wide, by a whole factor: the environment's
    # lookup of the result adds its own blur, a pixel of the result, which
    # on a small map would be a visible fraction of the map's pixels.
    factor = max(1, -(-REMAP_MIN_WIDTH // loaded.width))
    try:
        return native.equirect_remap(loaded, mapping.linear, mapping.offset,
                                     mapping.interpolation,
                                     size=(factor * loaded.width, factor * loaded.height))
    except native.SunlitError as error:
        raise world_hdri.WorldHdriError("%s: %s" % (label, error)) from error


def _cached_lighting(full_key, label, path, pixels, settings, rotation, strength, extract,
                     residual_shown, tell, mapping=None):
    cached = _cache.get(full_key)
    if cached is not None:
        _cache.move_to_end(full_key)
    else:
        with _load(path, pixels, label, settings) as original, \
                _world_frame(original, label, mapping) as loaded:
            try:
                environment, summary, warnings = _build(loaded, label, settings, rotation,
                                                        strength, extract, residual_shown,
                                                        full_key, mapping)
            except native.SunlitError as error:
                raise world_hdri.WorldHdriError("%s: %s" % (label, error)) from error
            summary.update(panorama=label, rotation_deg=rotation, strength=strength,
                           width=loaded.width, height=loaded.height, extract=extract)
        cached = (environment, summary, warnings)
        _cache[full_key] = cached
        while len(_cache) > CACHE_SIZE:
            _cache.popitem(last=False)
        if tell is not None:
            tell("INFO", "%s: %d source(s), %s, mode %s, sun scale %.4g"
                 % (label, len(summary.get("sources", [])),
                    summary.get("scene_kind") or "not classified", summary["mode"],
                    summary["scale"]))
    environment, summary, warnings = cached
    summary = dict(summary)
    line = not_daylight_warning(summary, settings.id_data.name, label)
    warnings = ([line] if line else []) + list(warnings)
    summary["warnings"] = list(warnings)
    return WorldLighting(environment, summary, warnings)


def uv_from_image_editor(x, y, width, height):
    """The panorama's (u, v) of a point of the Image Editor's image space:
    Blender's image space has (0, 0) at the bottom-left corner and (1, 1)
    at the top-right (Region.view2d.region_to_view); the library's v is 0
    at the top row. Pixel centres: a click anywhere in pixel (i, j) from
    the top gives ((i + 0.5) / width, (j + 0.5) / height). None outside."""
    if not (0.0 <= x <= 1.0 and 0.0 <= y <= 1.0) or width <= 0 or height <= 0:
        return None
    column = min(int(math.floor(x * width)), width - 1)
    row = min(int(math.floor((1.0 - y) * height)), height - 1)
    return (column + 0.5) / width, (row + 0.5) / height
