"""ctypes binding of the Sunlit C library: the only module that uses ctypes.

Everything else in the add-on and the Python tests goes through the classes
and functions here. Failures of the library raise SunlitError with the
library's own message (which names the file and the problem).

The library is looked up, in order: $SUNLIT_LIBRARY; lib/libsunlit.so beside
this file (an installed add-on); build/libsunlit.so of the source tree.
"""

import ctypes
import numbers
import os

import numpy as np

# The version this module was written against (sunlit.h SUNLIT_VERSION_*).
# The major and minor numbers must match the loaded library.
EXPECTED_VERSION = (0, 2)


class SunlitError(RuntimeError):
    """A library call failed; .status is the sunlit_status name."""

    def __init__(self, status, message):
        super().__init__(message or status)
        self.status = status


class SunlitBusy(SunlitError):
    """SUNLIT_ERROR_BUSY: the handle is in use by work that has not ended (a
    scene committed while a render of it runs). Nothing was changed: the
    call may succeed once that work is cancelled or has finished."""


def _error(status_name, message):
    """The SunlitError (or its subclass for the status) of a failure."""
    cls = SunlitBusy if status_name == "SUNLIT_ERROR_BUSY" else SunlitError
    return cls(status_name, message)


def _library_path():
    explicit = os.environ.get("SUNLIT_LIBRARY")
    if explicit:
        return explicit
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = [
        os.path.join(here, "lib", "libsunlit.so"),
        os.path.join(here, "..", "..", "build", "libsunlit.so"),
    ]
    for candidate in candidates:
        if os.path.exists(candidate):
            return os.path.normpath(candidate)
    raise SunlitError("SUNLIT_ERROR_IO",
                      "libsunlit.so not found (looked in %s); build it with "
                      "./build.sh or set SUNLIT_LIBRARY" % ", ".join(candidates))


_lib = None


def library():
    """The loaded CDLL, loaded and version-checked on first use."""
    global _lib
    if _lib is None:
        path = _library_path()
        try:
            lib = ctypes.CDLL(path)
        except OSError as error:
            # ctypes' OSError holds dlopen's text: missing, not a shared
            # object, of another architecture, a dependency missing.
            raise SunlitError("SUNLIT_ERROR_IO", "cannot load the Sunlit library %s: %s; "
                              "build it with ./build.sh or set SUNLIT_LIBRARY"
                              % (path, error)) from error
        # The version first, through the one function every version has:
        # another version may lack functions this module declares.
        try:
            version_number = lib.sunlit_version_number
        except AttributeError:
            raise SunlitError("SUNLIT_ERROR_UNSUPPORTED", "%s is not the Sunlit library (it "
                              "has no sunlit_version_number)" % path) from None
        version_number.restype, version_number.argtypes = ctypes.c_uint, []
        number = version_number()
        found = (number // 10000, number // 100 % 100)
        if found != EXPECTED_VERSION:
            raise SunlitError(
                "SUNLIT_ERROR_UNSUPPORTED",
                "the Sunlit library %s is version %d.%d.%d; this add-on needs %d.%d.x"
                % (path, number // 10000, number // 100 % 100, number % 100,
                   *EXPECTED_VERSION))
        try:
            _declare_all(lib)
        except AttributeError as error:
            raise SunlitError("SUNLIT_ERROR_UNSUPPORTED", "the Sunlit library %s lacks a "
                              "function this add-on needs: %s" % (path, error)) from None
        for mirror in _mirrors():
            check_mirror(lib, mirror)
        for c_enum, values in _enum_mirrors():
            check_enum(lib, c_enum, values)
        _lib = lib
    return _lib


def version():
    return library().sunlit_version_string().decode()


def _check(status):
    """Raise SunlitError for a non-zero sunlit_status."""
    if status != 0:
        lib = library()
        name = lib.sunlit_status_name(status).decode()
        message = lib.sunlit_last_error().decode(errors="replace")
        raise _error(name, message)


def _path_bytes(path):
    return os.fsencode(os.fspath(path))


# ---- declarations ----------------------------------------------------------
# Each module's functions are declared in one table so signatures are checked
# in one place; sections are added per module of the library.

_c_int, _c_double, _c_char_p, _c_void_p = (ctypes.c_int, ctypes.c_double,
                                           ctypes.c_char_p, ctypes.c_void_p)
_c_float_p = ctypes.POINTER(ctypes.c_float)
_c_double_p = ctypes.POINTER(ctypes.c_double)
_c_int64 = ctypes.c_int64


class _struct_p:
    """A parameter that points to public struct `c_name`, declared by name
    because the tables come before some mirrors: ctypes.POINTER of its
    mirror when the library is loaded (_resolve). ctypes then refuses,
    by the argument's position, a pointer to any other type."""

    def __init__(self, c_name):
        self.c_name = c_name

    def __repr__(self):
        return "_struct_p(%r)" % self.c_name


# ---- struct mirrors ----------------------------------------------------------
# Every public struct of sunlit.h starts with `size_t size`, set by its _init
# and checked by the library (docs/api.md). Each mirror below subclasses
# _Struct, which sets size on construction, and names its C struct in
# _c_name: when the library is loaded, every mirror's sizeof and each field's
# offset, size and kind (signed, unsigned, float, char, pointer, enum; array
# lengths) are compared with the library's own table (sunlit_struct_layout,
# sunlit_struct_field, sunlit_struct_field_type), and a mismatch refuses to
# load, naming the struct and the field.


class _Struct(ctypes.Structure):
    """A ctypes mirror of a public struct; size is set on construction."""

    _c_name = None

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.size = ctypes.sizeof(self)


def _subclasses(base):
    found, pending = [], list(base.__subclasses__())
    while pending:
        cls = pending.pop()
        pending.extend(cls.__subclasses__())
        found.append(cls)
    return found


def _mirrors():
    """Every mirror class (the subclasses of _Struct naming a C struct)."""
    return sorted((cls for cls in _subclasses(_Struct) if cls._c_name),
                  key=lambda cls: cls._c_name)


def struct_layout(lib, c_name):
    """The library's layout of struct `c_name`: (sizeof, minimum size,
    [(field, offset, size), ...]). Raises SunlitError for a name the
    library does not know."""
    size, min_size, fields = _struct_layout(lib, c_name, with_types=False)
    return size, min_size, fields


def struct_field_types(lib, c_name):
    """The library's types of the fields of struct `c_name`, in order:
    [(field, kind, element size, element count, enum name or None)], kind
    one of FIELD_KINDS' names."""
    return _struct_layout(lib, c_name, with_types=True)[2]


# sunlit_field_kind's values (pinned; checked against the library's enum
# table at load like every enum mirrored here).
FIELD_KINDS = {"signed": 0, "unsigned": 1, "float": 2, "char": 3, "pointer": 4, "enum": 5}
_FIELD_KIND_NAMES = {number: name for name, number in FIELD_KINDS.items()}


def _struct_layout(lib, c_name, with_types):
    size, min_size, count = ctypes.c_size_t(), ctypes.c_size_t(), _c_int()
    status = lib.sunlit_struct_layout(c_name.encode(), ctypes.byref(size),
                                      ctypes.byref(min_size),
                                      ctypes.byref(count))
    if status != 0:
        raise SunlitError(lib.sunlit_status_name(status).decode(),
                          lib.sunlit_last_error().decode(errors="replace"))
    fields = []
    for index in range(count.value):
        name, offset, field_size = (_c_char_p(), ctypes.c_size_t(),
                                    ctypes.c_size_t())
        _ = lib.sunlit_struct_field(c_name.encode(), index, ctypes.byref(name),
                                    ctypes.byref(offset),
                                    ctypes.byref(field_size))
        if not with_types:
            fields.append((name.value.decode(), offset.value, field_size.value))
            continue
        kind, element_size, element_count, enum_name = (
            _c_int(), ctypes.c_size_t(), ctypes.c_size_t(), _c_char_p())
        _ = lib.sunlit_struct_field_type(c_name.encode(), index, ctypes.byref(kind),
                                         ctypes.byref(element_size),
                                         ctypes.byref(element_count),
                                         ctypes.byref(enum_name))
        fields.append((name.value.decode(), _FIELD_KIND_NAMES.get(kind.value, kind.value),
                       element_size.value, element_count.value,
                       enum_name.value.decode() if enum_name.value else None))
    return size.value, min_size.value, fields


# The ctypes simple types by the letter ctypes gives them (_type_): the
# struct module's format characters.
_SIGNED_CODES, _UNSIGNED_CODES, _FLOAT_CODES = "bhilq", "BHILQ", "fdg"


def _mirror_field_type(ctype):
    """What a mirror field's ctypes type holds, as sunlit_struct_field_type
    says it: (kind, element size, element count)."""
    count = 1
    if issubclass(ctype, ctypes.Array):
        count, ctype = ctype._length_, ctype._type_
    if (issubclass(ctype, (ctypes._Pointer, ctypes.c_void_p, ctypes.c_char_p))
            or getattr(ctype, "_type_", None) in ("P", "z", "Z")):
        kind = "pointer"
    elif ctype is ctypes.c_char:
        kind = "char"
    else:
        code = getattr(ctype, "_type_", None)
        kind = ("signed" if code in _SIGNED_CODES else "unsigned" if code in _UNSIGNED_CODES
                else "float" if code in _FLOAT_CODES else "other %r" % (code,))
    return kind, ctypes.sizeof(ctype), count


def check_mirror(lib, cls):
    """Compare a ctypes mirror with the library's layout of its struct and
    raise SunlitError (SUNLIT_ERROR_UNSUPPORTED) naming the struct and the
    first field that differs: missing, extra, at another offset or of
    another size, or a different sizeof."""
    c_name = cls._c_name

    def refuse(detail):
        raise SunlitError(
            "SUNLIT_ERROR_UNSUPPORTED",
            "the ctypes mirror %s of %s does not match libsunlit %s: %s"
            % (cls.__name__, c_name, lib.sunlit_version_string().decode(),
               detail))

    try:
        size, _, fields = struct_layout(lib, c_name)
    except SunlitError as error:
        refuse(str(error))
    mirror = {name: (getattr(cls, name).offset, getattr(cls, name).size)
              for name, _ in cls._fields_}
    for name, offset, field_size in fields:
        if name not in mirror:
            refuse("it has no field %r (the library's is at offset %d, %d "
                   "bytes)" % (name, offset, field_size))
        if mirror[name] != (offset, field_size):
            refuse("field %r is at offset %d, %d bytes; the library's at "
                   "offset %d, %d bytes"
                   % (name, mirror[name][0], mirror[name][1], offset,
                      field_size))
    known = {name for name, _, _ in fields}
    for name, _ in cls._fields_:
        if name not in known:
            refuse("field %r is not in the library's struct" % name)
    if ctypes.sizeof(cls) != size:
        refuse("sizeof is %d, the library's %d" % (ctypes.sizeof(cls), size))
    # The types: a signed/unsigned or an int/float swap keeps every offset
    # and size, so each field's kind is compared too. An enum field is an
    # integer of the enum's size in the mirror (its values are checked
    # with the enum's, check_enum).
    ctypes_of = dict(cls._fields_)
    for name, kind, element_size, element_count, enum_name in struct_field_types(lib, c_name):
        found = _mirror_field_type(ctypes_of[name])
        if kind == "enum":
            expected_kinds = ("signed", "unsigned")
            what = "an integer holding a %s" % enum_name
        else:
            expected_kinds = (kind,)
            what = kind
        if found[0] not in expected_kinds or found[1:] != (element_size, element_count):
            refuse("field %r is %s of %d bytes x %d; the library's is %s of %d bytes x %d"
                   % (name, found[0], found[1], found[2], what, element_size,
                      element_count))


def _field_names(struct):
    """The fields of a mirror (class or instance) but its size."""
    return [name for name, _ in struct._fields_ if name != "size"]


def _struct_array(cls, count):
    """A ctypes array of `count` mirrors, each element's size set (array
    construction does not run the elements' __init__)."""
    array = (cls * max(count, 1))()
    for element in array:
        element.size = ctypes.sizeof(cls)
    return array



class _DetectParams(_Struct):
    _c_name = "sunlit_detect_params"
    _fields_ = [("size", ctypes.c_size_t),
                ("t1_factor", _c_double), ("t3_factor", _c_double),
                ("radius_deg", _c_double), ("hemisphere_factor", _c_double),
                ("min_seed_luminance", _c_double),
                ("max_sources", _c_int), ("fill", _c_int),
                ("clip_tolerance", _c_double)]


class _Source(_Struct):
    _c_name = "sunlit_source"
    _fields_ = [("size", ctypes.c_size_t),
                ("direction", _c_double * 3), ("elevation_deg", _c_double),
                ("azimuth_deg", _c_double), ("angular_radius_deg", _c_double),
                ("solid_angle_sr", _c_double), ("pixels", _c_int64),
                ("irradiance_rgb", _c_double * 3),
                ("illuminance_normal_lx", _c_double),
                ("illuminance_h_lx", _c_double), ("peak_luminance", _c_double),
                ("clipped", _c_int), ("disc_radius_deg", _c_double),
                ("region_radius_deg", _c_double), ("is_sun", _c_int),
                ("colour_plausible", _c_int), ("daylight_rgb", _c_double * 3),
                ("colour_duv", _c_double)]


class _Analysis(_Struct):
    _c_name = "sunlit_analysis"
    _fields_ = [("size", ctypes.c_size_t),
                ("width", _c_int), ("height", _c_int),
                ("nits_per_unit", _c_double), ("nits_source", _c_int),
                ("max_luminance", _c_double),
                ("min_positive_luminance", _c_double),
                ("dynamic_range", _c_double),
                ("dynamic_range_floored", _c_double),
                ("sources_illuminance_h", _c_double),
                ("sky_illuminance_h", _c_double),
                ("sun_sky_ratio", _c_double), ("source_count", _c_int),
                ("negative_pixels", _c_int64), ("nan_pixels", _c_int64),
                ("inf_pixels", _c_int64), ("verdict", _c_int),
                ("warnings", ctypes.c_uint), ("clamped_pixels", _c_int64),
                ("implied_nits_per_unit", _c_double)]


class _ImageFileInfo(_Struct):
    _c_name = "sunlit_image_file_info"
    _fields_ = [("size", ctypes.c_size_t),
                ("display_x", _c_int), ("display_y", _c_int),
                ("display_width", _c_int), ("display_height", _c_int),
                ("data_x", _c_int), ("data_y", _c_int),
                ("data_width", _c_int), ("data_height", _c_int),
                ("partial_data_window", _c_int),
                ("uncovered_pixels", _c_int64), ("dropped_pixels", _c_int64),
                ("low_dynamic_range", _c_int), ("decoded_to_linear", _c_int),
                ("bits_per_channel", _c_int)]


_DECLARATIONS = {
    # core
    "sunlit_version_number": (ctypes.c_uint, []),
    "sunlit_version_string": (_c_char_p, []),
    "sunlit_status_name": (_c_char_p, [_c_int]),
    "sunlit_last_error": (_c_char_p, []),
    "sunlit_clear_error": (None, []),
    # struct layouts (the mirror check below)
    "sunlit_struct_layout": (_c_int, [_c_char_p, ctypes.POINTER(ctypes.c_size_t),
                                      ctypes.POINTER(ctypes.c_size_t),
                                      ctypes.POINTER(_c_int)]),
    "sunlit_struct_field": (_c_int, [_c_char_p, _c_int, ctypes.POINTER(_c_char_p),
                                     ctypes.POINTER(ctypes.c_size_t),
                                     ctypes.POINTER(ctypes.c_size_t)]),
    "sunlit_struct_count": (_c_int, []),
    "sunlit_struct_name": (_c_char_p, [_c_int]),
    "sunlit_struct_field_type": (_c_int, [_c_char_p, _c_int, ctypes.POINTER(_c_int),
                                          ctypes.POINTER(ctypes.c_size_t),
                                          ctypes.POINTER(ctypes.c_size_t),
                                          ctypes.POINTER(_c_char_p)]),
    "sunlit_enum_count": (_c_int, []),
    "sunlit_enum_name": (_c_char_p, [_c_int]),
    "sunlit_enum_layout": (_c_int, [_c_char_p, ctypes.POINTER(ctypes.c_size_t),
                                    ctypes.POINTER(_c_int)]),
    "sunlit_enum_constant": (_c_int, [_c_char_p, _c_int, ctypes.POINTER(_c_char_p),
                                      ctypes.POINTER(_c_int64)]),
    # image
    "sunlit_image_load": (_c_int, [_c_char_p, ctypes.POINTER(_c_void_p)]),
    "sunlit_image_create": (_c_int, [_c_int, _c_int, _c_float_p,
                                     ctypes.POINTER(_c_void_p)]),
    "sunlit_image_destroy": (None, [_c_void_p]),
    "sunlit_image_width": (_c_int, [_c_void_p]),
    "sunlit_image_height": (_c_int, [_c_void_p]),
    "sunlit_image_pixels": (_c_float_p, [_c_void_p]),
    "sunlit_image_nits_per_unit": (_c_double, [_c_void_p,
                                               ctypes.POINTER(_c_int)]),
    "sunlit_image_set_nits_per_unit": (_c_int, [_c_void_p, _c_double]),
    "sunlit_image_write_exr": (_c_int, [_c_void_p, _c_char_p]),
    "sunlit_image_file_info_init": (None, [ctypes.POINTER(_ImageFileInfo)]),
    "sunlit_image_get_file_info": (_c_int, [_c_void_p,
                                            ctypes.POINTER(_ImageFileInfo)]),
    "sunlit_image_horizontal_illuminance": (_c_int, [_c_void_p, _c_double_p]),
    "sunlit_equirect_direction": (None, [_c_double, _c_double, _c_double * 3]),
    "sunlit_equirect_uv": (None, [_c_double * 3, _c_double_p, _c_double_p]),
    "sunlit_equirect_pixel_solid_angle": (_c_double, [_c_int, _c_int, _c_int]),
    "sunlit_direction_to_elevation_azimuth": (None, [_c_double * 3, _c_double_p,
                                                     _c_double_p]),
    # detect
    "sunlit_detect_params_init": (None, [ctypes.POINTER(_DetectParams)]),
    "sunlit_detect": (_c_int, [_c_void_p, ctypes.POINTER(_DetectParams),
                               ctypes.POINTER(_c_void_p)]),
    "sunlit_extraction_destroy": (None, [_c_void_p]),
    "sunlit_extraction_source_count": (_c_int, [_c_void_p]),
    "sunlit_extraction_source": (_c_int, [_c_void_p, _c_int,
                                          ctypes.POINTER(_Source)]),
    "sunlit_extraction_residual": (_c_int, [_c_void_p, _c_void_p,
                                            ctypes.POINTER(_c_void_p)]),
    "sunlit_extraction_apply": (_c_int, [_c_void_p, _c_void_p]),
    "sunlit_extraction_region": (_c_int, [_c_void_p, _c_int,
                                          ctypes.POINTER(_c_int64), _c_int64,
                                          ctypes.POINTER(_c_int64)]),
    "sunlit_extraction_create": (_c_int, [_c_void_p, ctypes.POINTER(_DetectParams),
                                          ctypes.POINTER(_Source), _c_int,
                                          ctypes.POINTER(_c_int64),
                                          ctypes.POINTER(_c_int64), _c_int64,
                                          ctypes.POINTER(_c_void_p)]),
    "sunlit_extraction_segment_means": (_c_int, [_c_void_p, _c_double * 16]),
    "sunlit_extraction_write_overlay": (_c_int, [_c_void_p, _c_void_p,
                                                 _c_char_p]),
    # analyze
    "sunlit_analyze": (_c_int, [_c_void_p, _c_void_p,
                                ctypes.POINTER(_Analysis)]),
    "sunlit_warning_text": (_c_char_p, [_c_int]),
    "sunlit_warning_name": (_c_char_p, [_c_int]),
    "sunlit_verdict_name": (_c_char_p, [_c_int]),
    # sky (the struct arguments are passed with ctypes.byref; their layouts
    # are the _Daylight, _SkyRenderParams and _SkyRenderInfo classes below)
    "sunlit_cie_sky_type_count": (_c_int, []),
    "sunlit_cie_sky_parameters": (_c_int, [_c_int, _c_double * 5,
                                           ctypes.POINTER(_c_char_p)]),
    "sunlit_cie_relative_luminance": (_c_int, [_c_int, _c_double, _c_double,
                                               _c_double * 3, _c_double_p]),
    "sunlit_cie_horizontal_integral": (_c_int, [_c_int, _c_double,
                                                _c_double_p]),
    "sunlit_cie_zenith_luminance": (_c_int, [_c_int, _c_double, _c_double,
                                             _c_double_p]),
    "sunlit_sky_condition_name": (_c_char_p, [_c_int]),
    "sunlit_air_mass": (_c_double, [_c_double]),
    "sunlit_eccentricity_factor": (_c_double, [_c_int]),
    "sunlit_daylight_compute": (_c_int, [_c_double, _c_int, _c_int,
                                         _struct_p("sunlit_daylight")]),
    "sunlit_sky_render_params_init": (None, [_struct_p("sunlit_sky_render_params")]),
    "sunlit_sky_render": (_c_int, [_struct_p("sunlit_sky_render_params"),
                                   ctypes.POINTER(_c_void_p),
                                   _struct_p("sunlit_sky_render_info"),
                                   _struct_p("sunlit_daylight")]),
    # solar (struct arguments are passed with ctypes.byref; their layouts are
    # the _Datetime, _SolarParams, _SunPosition, _SunDay and _Location
    # classes in the solar section at the end of this file)
    "sunlit_datetime_validate": (_c_int, [_struct_p("sunlit_datetime")]),
    "sunlit_datetime_to_julian_day": (_c_int, [_struct_p("sunlit_datetime"), _c_double_p]),
    "sunlit_datetime_from_julian_day": (_c_int, [_c_double, _c_double,
                                                 _struct_p("sunlit_datetime")]),
    "sunlit_datetime_parse": (_c_int, [_c_char_p, _struct_p("sunlit_datetime")]),
    "sunlit_datetime_format": (_c_int, [_struct_p("sunlit_datetime"), _c_int, _c_char_p,
                                        ctypes.c_size_t]),
    "sunlit_solar_params_init": (None, [_struct_p("sunlit_solar_params")]),
    "sunlit_sun_position_compute": (_c_int, [_struct_p("sunlit_solar_params"),
                                             _struct_p("sunlit_datetime"),
                                             _struct_p("sunlit_sun_position")]),
    "sunlit_sun_position_at_julian_day": (_c_int, [_struct_p("sunlit_solar_params"),
                                                   _c_double,
                                                   _struct_p("sunlit_sun_position")]),
    "sunlit_sun_incidence_deg": (_c_double, [_struct_p("sunlit_sun_position"), _c_double,
                                             _c_double]),
    "sunlit_sun_day_compute": (_c_int, [_struct_p("sunlit_solar_params"),
                                        _struct_p("sunlit_datetime"),
                                        _struct_p("sunlit_sun_day")]),
    "sunlit_sun_day_kind_name": (_c_char_p, [_c_int]),
    "sunlit_location_count": (_c_int, []),
    "sunlit_location_get": (_c_int, [_c_int, _struct_p("sunlit_location")]),
    "sunlit_location_find": (_c_int, [_c_char_p, _struct_p("sunlit_location")]),
    "sunlit_time_zone_offset_at": (_c_int, [_c_char_p, _c_double,
                                            _struct_p("sunlit_time_zone_offset")]),
    "sunlit_time_zone_localize": (_c_int, [_c_char_p, _struct_p("sunlit_datetime"),
                                           _struct_p("sunlit_time_zone_offset")]),
    # correct (struct arguments are passed with ctypes.byref; their layouts
    # are the classes in the correct section at the end of this file)
    "sunlit_compensation_params_init": (None, [_struct_p("sunlit_compensation_params")]),
    "sunlit_correct_compensate": (_c_int, [_c_void_p, _c_void_p,
                                           _struct_p("sunlit_compensation_params"),
                                           _struct_p("sunlit_compensation")]),
    "sunlit_correct_scaled_sources": (_c_int, [_c_void_p, _c_double,
                                               _struct_p("sunlit_source"), _c_int,
                                               ctypes.POINTER(_c_int)]),
    "sunlit_sun_fit_params_init": (None, [_struct_p("sunlit_sun_fit_params")]),
    "sunlit_correct_fit_sun": (_c_int, [_struct_p("sunlit_solar_params"),
                                        _struct_p("sunlit_datetime"),
                                        _struct_p("sunlit_sun_fit_params"), _c_double * 3,
                                        _struct_p("sunlit_sun_fit")]),
    "sunlit_correct_fit_sky_type": (_c_int, [_c_void_p, _c_void_p, _c_double, _c_double,
                                             _struct_p("sunlit_sky_type_fit")]),
    "sunlit_correct_open_sky_points": (_c_int, [_c_void_p, _c_void_p, _c_double,
                                                _c_double, ctypes.POINTER(_c_double),
                                                ctypes.c_int64,
                                                ctypes.POINTER(ctypes.c_int64),
                                                ctypes.POINTER(_c_int)]),
    "sunlit_correct_suggest_sky_pixels": (_c_int, [_c_void_p, _c_void_p, _c_int, _c_double,
                                                   _c_double, _struct_p("sunlit_sky_pixel"),
                                                   _c_int, ctypes.POINTER(_c_int)]),
    "sunlit_reconstruction_params_init": (None, [_struct_p("sunlit_reconstruction_params")]),
    "sunlit_correct_reconstruct": (_c_int, [_c_void_p, _c_void_p,
                                            _struct_p("sunlit_solar_params"),
                                            _struct_p("sunlit_datetime"),
                                            _struct_p("sunlit_sun_fit_params"),
                                            _struct_p("sunlit_reconstruction_params"),
                                            _struct_p("sunlit_reconstruction"),
                                            _struct_p("sunlit_sun_fit"),
                                            _struct_p("sunlit_daylight")]),
    "sunlit_correction_warning_name": (_c_char_p, [_c_int]),
    "sunlit_correction_warning_text": (_c_char_p, [_c_int]),
    # brdf
    "sunlit_brdf_create": (_c_int, [_c_int, _c_double_p, _c_int, _c_double_p,
                                    _c_int, _c_double_p,
                                    ctypes.POINTER(_c_void_p)]),
    "sunlit_brdf_destroy": (None, [_c_void_p]),
    "sunlit_brdf_default_axes": (_c_int, [_c_int, _c_int, _c_int, _c_double_p,
                                          _c_double_p, _c_double_p]),
    "sunlit_brdf_axis_size": (_c_int, [_c_void_p, _c_int]),
    "sunlit_brdf_axis_values": (_c_int, [_c_void_p, _c_int, _c_double_p,
                                         _c_int, ctypes.POINTER(_c_int)]),
    "sunlit_brdf_memory_bytes": (ctypes.c_size_t, [_c_void_p]),
    "sunlit_brdf_set_value": (_c_int, [_c_void_p, _c_int, _c_int, _c_int,
                                       _c_double * 3]),
    "sunlit_brdf_get_value": (_c_int, [_c_void_p, _c_int, _c_int, _c_int,
                                       _c_double * 3]),
    "sunlit_brdf_set_values": (_c_int, [_c_void_p, _c_double_p,
                                        ctypes.c_size_t]),
    "sunlit_brdf_prepare": (_c_int, [_c_void_p]),
    "sunlit_brdf_evaluate": (None, [_c_void_p, _c_double * 3, _c_double * 3,
                                    _c_double * 3]),
    "sunlit_brdf_evaluate_angles": (None, [_c_void_p, _c_double, _c_double,
                                           _c_double, _c_double * 3]),
    "sunlit_brdf_directions_to_angles": (None, [_c_double * 3, _c_double * 3,
                                                _c_double_p, _c_double_p,
                                                _c_double_p]),
    "sunlit_brdf_angles_to_directions": (None, [_c_double, _c_double,
                                                _c_double, _c_double * 3,
                                                _c_double * 3]),
    "sunlit_brdf_sample": (_c_int, [_c_void_p, _c_double * 3, _c_double,
                                    _c_double, _c_double * 3, _c_double_p,
                                    _c_double * 3]),
    "sunlit_brdf_pdf": (_c_int, [_c_void_p, _c_double * 3, _c_double * 3,
                                 _c_double_p]),
    "sunlit_brdf_albedo": (_c_int, [_c_void_p, _c_double, _c_double * 3]),
    "sunlit_brdf_reciprocity_error": (_c_int, [_c_void_p, _c_double_p]),
    "sunlit_brdf_load_ddr": (_c_int, [_c_char_p, ctypes.POINTER(_c_void_p)]),
    "sunlit_brdf_save_ddr": (_c_int, [_c_void_p, _c_char_p]),
    "sunlit_brdf_load_merl": (_c_int, [_c_char_p, _c_int, _c_int, _c_int,
                                       ctypes.POINTER(_c_void_p)]),
    "sunlit_brdf_model_params_init": (None, [_struct_p("sunlit_brdf_model_params")]),
    "sunlit_brdf_model_evaluate": (_c_int, [_struct_p("sunlit_brdf_model_params"),
                                            _c_double * 3, _c_double * 3, _c_double * 3]),
    "sunlit_brdf_model_albedo": (_c_int, [_struct_p("sunlit_brdf_model_params"), _c_double,
                                          _c_double * 3]),
    "sunlit_brdf_bake": (_c_int, [_struct_p("sunlit_brdf_model_params"), _c_int, _c_int,
                                  _c_int, ctypes.POINTER(_c_void_p)]),
}


def _declare_all(lib):
    mirrors = {cls._c_name: cls for cls in _subclasses(_Struct) if cls._c_name}
    for table in (_DECLARATIONS, _DEVICE_DECLARATIONS):
        for name, (restype, argtypes) in table.items():
            function = getattr(lib, name)
            function.restype = restype
            function.argtypes = [_resolve(argtype, mirrors) for argtype in argtypes]


def _resolve(argtype, mirrors):
    if not isinstance(argtype, _struct_p):
        return argtype
    if argtype.c_name not in mirrors:
        raise SunlitError("SUNLIT_ERROR_INTERNAL", "native.py declares a pointer to %s, "
                          "which has no mirror" % argtype.c_name)
    return ctypes.POINTER(mirrors[argtype.c_name])


# ---- handles ---------------------------------------------------------------


class _Handle:
    """Owns one library handle and destroys it once: on close(), at the end
    of a `with` block, or when collected. Subclasses name their destroy
    function; a borrowed handle (owned=False) is never destroyed.

    A handle the library says must outlive another (a scene's device, a
    render's scene: sunlit_render.h) is kept by it (_outlives), and its
    destroy waits for the last of those to be destroyed. Holding a Python
    reference is not enough: objects in a reference cycle are finalized in
    any order (at interpreter exit, for one), and a device destroyed before
    its scene is a use after free in the scene's destroy."""

    _destroy = None

    def __init__(self, handle, owned=True):
        self._handle = _c_void_p(handle)
        self._owned = owned
        self._dependents = 0      # live handles that need this one
        self._close_pending = False
        self._needs = []          # the handles this one needs

    def _outlives(self, needed):
        """Record that `needed` (a _Handle, or None) must outlive this one."""
        if isinstance(needed, _Handle):
            needed._dependents += 1
            self._needs.append(needed)

    def close(self):
        if self._dependents > 0:
            self._close_pending = True  # destroyed when its last dependent is
            return
        if self._handle and self._handle.value and self._owned:
            getattr(library(), self._destroy)(self._handle)
        self._handle = _c_void_p()
        self._close_pending = False
        needs, self._needs = self._needs, []
        for needed in needs:
            needed._dependents -= 1
            if needed._close_pending and needed._dependents == 0:
                needed.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the process frees it
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def handle(self):
        return self._handle


# ---- images ----------------------------------------------------------------

NITS_SOURCES = {0: "default", 1: "file", 2: "caller"}


class Image(_Handle):
    """A sunlit_image handle. Build one with Image.load(path) or
    Image.from_array(rgb) (an H x W x 3 float array, top row first)."""

    _destroy = "sunlit_image_destroy"

    @classmethod
    def load(cls, path):
        handle = _c_void_p()
        _check(library().sunlit_image_load(_path_bytes(path),
                                           ctypes.byref(handle)))
        return cls(handle.value)

    @classmethod
    def from_array(cls, rgb, nits_per_unit=None):
        rgb = np.ascontiguousarray(rgb, dtype=np.float32)
        if rgb.ndim != 3 or rgb.shape[2] != 3:
            raise ValueError("expected an H x W x 3 array, got shape %s"
                             % (rgb.shape,))
        handle = _c_void_p()
        _check(library().sunlit_image_create(
            rgb.shape[1], rgb.shape[0], rgb.ctypes.data_as(_c_float_p),
            ctypes.byref(handle)))
        image = cls(handle.value)
        if nits_per_unit is not None:
            image.nits_per_unit = nits_per_unit
        return image

    @property
    def width(self):
        return library().sunlit_image_width(self._handle)

    @property
    def height(self):
        return library().sunlit_image_height(self._handle)

    def to_array(self):
        """A copy of the pixels as an H x W x 3 float32 array."""
        pointer = library().sunlit_image_pixels(self._handle)
        count = self.width * self.height * 3
        flat = np.ctypeslib.as_array(pointer, shape=(count,))
        return flat.reshape(self.height, self.width, 3).copy()

    @property
    def nits_per_unit(self):
        return library().sunlit_image_nits_per_unit(self._handle, None)

    @nits_per_unit.setter
    def nits_per_unit(self, value):
        _check(library().sunlit_image_set_nits_per_unit(self._handle,
                                                        float(value)))

    @property
    def nits_source(self):
        source = _c_int()
        library().sunlit_image_nits_per_unit(self._handle, ctypes.byref(source))
        return NITS_SOURCES.get(source.value, "unknown")

    @property
    def file_info(self):
        """How the file became this image: display and data windows, black
        (uncovered) and dropped pixels, low dynamic range and decoding."""
        info = _ImageFileInfo()
        library().sunlit_image_file_info_init(ctypes.byref(info))
        _check(library().sunlit_image_get_file_info(self._handle,
                                                    ctypes.byref(info)))
        result = {name: getattr(info, name) for name, _ in info._fields_
                  if name != "size"}
        for flag in ("partial_data_window", "low_dynamic_range",
                     "decoded_to_linear"):
            result[flag] = bool(result[flag])
        return result

    def write_exr(self, path):
        _check(library().sunlit_image_write_exr(self._handle,
                                                _path_bytes(path)))

    def horizontal_illuminance(self):
        lux = _c_double()
        _check(library().sunlit_image_horizontal_illuminance(
            self._handle, ctypes.byref(lux)))
        return lux.value


def equirect_direction(u, v):
    out = (_c_double * 3)()
    library().sunlit_equirect_direction(u, v, out)
    return np.array(out[:])


def equirect_uv(direction):
    d = (_c_double * 3)(*[float(x) for x in direction])
    u, v = _c_double(), _c_double()
    library().sunlit_equirect_uv(d, ctypes.byref(u), ctypes.byref(v))
    return u.value, v.value


def elevation_azimuth(direction):
    """(elevation, azimuth) in degrees of a world direction: above the
    horizon, and from north (+Y) towards east (+X) in [0, 360)."""
    d = (_c_double * 3)(*[float(x) for x in direction])
    elevation, azimuth = _c_double(), _c_double()
    library().sunlit_direction_to_elevation_azimuth(d, ctypes.byref(elevation),
                                                    ctypes.byref(azimuth))
    return elevation.value, azimuth.value


def pixel_solid_angle(width, height, row):
    return library().sunlit_equirect_pixel_solid_angle(width, height, row)


# ---- detection and analysis --------------------------------------------------

FILL_MODES = {"zero": 0, "surround": 1}
VERDICTS = {0: "low_range", 1: "partly_cloudy", 2: "visible_sun",
            3: "needs_calibration"}


def detect_params(**overrides):
    """The library's default detection parameters with `overrides` applied
    (t1_factor, t3_factor, radius_deg, hemisphere_factor, min_seed_luminance,
    max_sources, fill ("zero" or "surround"), clip_tolerance)."""
    params = _DetectParams()
    library().sunlit_detect_params_init(ctypes.byref(params))
    for name, value in overrides.items():
        if name == "fill" and isinstance(value, str):
            value = FILL_MODES[value]
        if name == "size" or not hasattr(params, name):
            raise TypeError("unknown detection parameter %r" % name)
        setattr(params, name, value)
    return params


def _source_dict(source):
    return {
        "direction": list(source.direction),
        "elevation_deg": source.elevation_deg,
        "azimuth_deg": source.azimuth_deg,
        "angular_radius_deg": source.angular_radius_deg,
        "solid_angle_sr": source.solid_angle_sr,
        "pixels": source.pixels,
        "irradiance_rgb": list(source.irradiance_rgb),
        "illuminance_normal": source.illuminance_normal_lx,
        "illuminance_h": source.illuminance_h_lx,
        "peak_luminance": source.peak_luminance,
        "clipped": bool(source.clipped),
        "disc_radius_deg": source.disc_radius_deg,
        "region_radius_deg": source.region_radius_deg,
        "is_sun": bool(source.is_sun),
        "colour_plausible": bool(source.colour_plausible),
        "daylight_rgb": list(source.daylight_rgb),
        "colour_duv": source.colour_duv,
    }


# The fields of sunlit_source that _source_dict names otherwise.
_SOURCE_KEYS = {"illuminance_normal_lx": "illuminance_normal",
                "illuminance_h_lx": "illuminance_h"}


def _source_struct(source, into):
    """Fill the _Source `into` from a dict of _source_dict (every key)."""
    keys = set(source)
    for name in _field_names(_Source):
        key = _SOURCE_KEYS.get(name, name)
        if key not in source:
            raise ValueError("a saved source lacks %r" % key)
        value = source[key]
        if isinstance(value, (list, tuple)):
            getattr(into, name)[:] = [float(v) for v in value]
        elif isinstance(value, bool):
            setattr(into, name, int(value))
        else:
            setattr(into, name, value)
        keys.discard(key)
    if keys:
        raise ValueError("a saved source has unknown fields %s" % sorted(keys))
    return into


class Extraction(_Handle):
    """The result of detect() or rebuild_extraction(): sources (list of
    dicts), the residual map, each source's region."""

    _destroy = "sunlit_extraction_destroy"

    def __init__(self, handle, image):
        super().__init__(handle)
        self._image = image  # the map detected: the residual is made from it

    @property
    def sources(self):
        lib = library()
        result = []
        for i in range(lib.sunlit_extraction_source_count(self._handle)):
            source = _Source()
            _check(lib.sunlit_extraction_source(self._handle, i,
                                                ctypes.byref(source)))
            result.append(_source_dict(source))
        return result

    def residual_image(self):
        """The residual map as a new Image."""
        handle = _c_void_p()
        _check(library().sunlit_extraction_residual(
            self._handle, self._image.handle, ctypes.byref(handle)))
        return Image(handle.value)

    def residual(self):
        """The residual map as an H x W x 3 float32 array."""
        with self.residual_image() as image:
            return image.to_array()

    def region(self, index):
        """Pixel indices (row * width + column) of source `index`."""
        lib = library()
        count = _c_int64()
        _check(lib.sunlit_extraction_region(self._handle, index, None, 0,
                                            ctypes.byref(count)))
        indices = (_c_int64 * max(count.value, 1))()
        _check(lib.sunlit_extraction_region(self._handle, index, indices,
                                            count.value, ctypes.byref(count)))
        return np.array(indices[:count.value], dtype=np.int64)

    def segment_means(self):
        means = (_c_double * 16)()
        _check(library().sunlit_extraction_segment_means(self._handle, means))
        return np.array(means[:]).reshape(2, 8)

    def write_overlay(self, image, path):
        _check(library().sunlit_extraction_write_overlay(
            self._handle, image.handle, _path_bytes(path)))


def detect(image, **overrides):
    """Detect the bright sources of an Image (paper section 2)."""
    params = detect_params(**overrides)
    handle = _c_void_p()
    _check(library().sunlit_detect(image.handle, ctypes.byref(params),
                                   ctypes.byref(handle)))
    return Extraction(handle.value, image)


def rebuild_extraction(image, sources, regions, **overrides):
    """The extraction detect(image, **overrides) made, rebuilt without
    detecting (sunlit_extraction_create): `sources` as Extraction.sources
    gave them (dicts), `regions` one sequence of pixel indices per source
    (Extraction.region, in any order). The residual, sources and lights
    equal the detection's bit for bit; SunlitError names what does not
    fit (an index outside the map, a pixel twice, a NaN, a count)."""
    if len(sources) != len(regions):
        raise ValueError("%d sources but %d regions" % (len(sources), len(regions)))
    params = detect_params(**overrides)
    structs = _struct_array(_Source, len(sources))
    for source, element in zip(sources, structs):
        _source_struct(source, element)
    parts = [np.ascontiguousarray(region, dtype=np.int64).ravel() for region in regions]
    sizes = np.array([part.size for part in parts] or [0], dtype=np.int64)
    pixels = np.ascontiguousarray(np.concatenate(parts) if parts else np.zeros(1, np.int64))
    count = int(sum(part.size for part in parts))
    handle = _c_void_p()
    _check(library().sunlit_extraction_create(
        image.handle, ctypes.byref(params), structs, len(sources),
        sizes.ctypes.data_as(ctypes.POINTER(_c_int64)),
        pixels.ctypes.data_as(ctypes.POINTER(_c_int64)), count, ctypes.byref(handle)))
    return Extraction(handle.value, image)


_WARNING_BITS = [1 << i for i in range(32)]


def analyze(image, extraction):
    """The plausibility report (paper section 3) as a dict."""
    lib = library()
    a = _Analysis()
    _check(lib.sunlit_analyze(image.handle, extraction.handle, ctypes.byref(a)))
    result = {name: getattr(a, name) for name in _field_names(_Analysis)}
    result["verdict"] = VERDICTS.get(a.verdict, "unknown")
    result["nits_source"] = NITS_SOURCES.get(a.nits_source, "unknown")
    result["warnings"] = [lib.sunlit_warning_name(bit).decode()
                          for bit in _WARNING_BITS if a.warnings & bit]
    return result


# ---- sky ---------------------------------------------------------------------
# The CIE general sky, the IES daylight levels and the sky panorama renderer
# (module sky; docs/sky.md).

SKY_CONDITIONS = {"clear": 0, "partly_cloudy": 1, "partly": 1, "overcast": 2}


class _Daylight(_Struct):
    _c_name = "sunlit_daylight"
    _fields_ = [("size", ctypes.c_size_t),
                ("sun_elevation_deg", _c_double), ("day_of_year", _c_int),
                ("condition", _c_int), ("eccentricity_factor", _c_double),
                ("e_extraterrestrial_lx", _c_double), ("air_mass", _c_double),
                ("e_direct_normal_lx", _c_double),
                ("e_direct_horizontal_lx", _c_double),
                ("e_sky_horizontal_lx", _c_double),
                ("e_global_horizontal_lx", _c_double), ("ratio", _c_double)]


class _SkyRenderParams(_Struct):
    _c_name = "sunlit_sky_render_params"
    _fields_ = [("size", ctypes.c_size_t),
                ("width", _c_int), ("cie_type", _c_int),
                ("sun_elevation_deg", _c_double), ("sun_azimuth_deg", _c_double),
                ("day_of_year", _c_int), ("condition", _c_int),
                ("include_sun", _c_int), ("sun_angular_radius_deg", _c_double),
                ("hdri_rotation_deg", _c_double), ("ground_albedo", _c_double),
                ("supersampling", _c_int), ("threads", _c_int)]


class _SkyRenderInfo(_Struct):
    _c_name = "sunlit_sky_render_info"
    _fields_ = [("size", ctypes.c_size_t),
                ("zenith_luminance_nits", _c_double),
                ("ground_luminance_nits", _c_double),
                ("sun_luminance_nits", _c_double),
                ("sun_solid_angle_sr", _c_double),
                ("sun_drawn_solid_angle_sr", _c_double),
                ("sun_direction_image", _c_double * 3),
                ("sun_pixels", _c_int64), ("map_sun_irradiance_lx", _c_double)]


def _condition_code(condition):
    if isinstance(condition, int):
        return condition
    try:
        return SKY_CONDITIONS[condition]
    except KeyError:
        raise ValueError("sky condition must be one of %s, got %r"
                         % (", ".join(sorted(SKY_CONDITIONS)), condition))


def _struct_dict(struct):
    result = {}
    for name in _field_names(struct):
        value = getattr(struct, name)
        if isinstance(value, ctypes.Structure):
            value = _struct_dict(value)
        elif isinstance(value, ctypes.Array):
            value = list(value)
        result[name] = value
    return result


def cie_sky_type_count():
    return library().sunlit_cie_sky_type_count()


def cie_sky_parameters(sky_type):
    """(a, b, c, d, e) and the description of CIE sky type 1..15."""
    abcde = (_c_double * 5)()
    text = _c_char_p()
    _check(library().sunlit_cie_sky_parameters(sky_type, abcde,
                                               ctypes.byref(text)))
    return tuple(abcde), text.value.decode()


def cie_relative_luminance(sky_type, sun_elevation_deg, sun_azimuth_deg,
                           direction):
    """L / L_z of CIE sky type 1..15 in a world direction (Z up)."""
    d = (_c_double * 3)(*[float(x) for x in direction])
    value = _c_double()
    _check(library().sunlit_cie_relative_luminance(
        sky_type, sun_elevation_deg, sun_azimuth_deg, d, ctypes.byref(value)))
    return value.value


def cie_horizontal_integral(sky_type, sun_elevation_deg):
    """The integral of (L / L_z) cos(theta) over the upper hemisphere, sr."""
    value = _c_double()
    _check(library().sunlit_cie_horizontal_integral(
        sky_type, sun_elevation_deg, ctypes.byref(value)))
    return value.value


def cie_zenith_luminance(sky_type, sun_elevation_deg, e_sky_horizontal_lx):
    """The zenith luminance (cd/m^2) giving that horizontal sky illuminance."""
    value = _c_double()
    _check(library().sunlit_cie_zenith_luminance(
        sky_type, sun_elevation_deg, e_sky_horizontal_lx, ctypes.byref(value)))
    return value.value


def air_mass(zenith_deg):
    """Kasten & Young (1989) relative optical air mass."""
    return library().sunlit_air_mass(zenith_deg)


def eccentricity_factor(day_of_year):
    return library().sunlit_eccentricity_factor(day_of_year)


def daylight(sun_elevation_deg, day_of_year=0, condition="clear"):
    """The IES daylight levels (lux) as a dict; condition 'clear',
    'partly_cloudy' (or 'partly') or 'overcast'."""
    out = _Daylight()
    _check(library().sunlit_daylight_compute(
        sun_elevation_deg, day_of_year, _condition_code(condition),
        ctypes.byref(out)))
    return _daylight_dict(out)


def _daylight_dict(out):
    result = _struct_dict(out)
    result["condition"] = library().sunlit_sky_condition_name(
        out.condition).decode()
    return result


def _sky_render_params(options, caller, refused):
    """sunlit_sky_render_params from keyword options over the library's
    defaults; an option not a field (or in `refused`) is a TypeError."""
    params = _SkyRenderParams()
    library().sunlit_sky_render_params_init(ctypes.byref(params))
    names = set(_field_names(_SkyRenderParams)) - refused
    for name, value in options.items():
        if name not in names:
            raise TypeError("%s: unknown option %r" % (caller, name))
        if name == "condition":
            value = _condition_code(value)
        elif name == "include_sun":
            value = int(bool(value))
        setattr(params, name, value)
    return params


def render_sky(**options):
    """Render a sky panorama; keyword options are the fields of
    sunlit_sky_render_params (width, cie_type, sun_elevation_deg,
    sun_azimuth_deg, day_of_year, condition, include_sun,
    sun_angular_radius_deg, hdri_rotation_deg, ground_albedo, supersampling,
    threads), unset ones keep the library's defaults. Returns (Image, info)
    with info a dict of sunlit_sky_render_info."""
    params = _sky_render_params(options, "render_sky", set())
    handle = _c_void_p()
    info = _SkyRenderInfo()
    levels = _Daylight()
    _check(library().sunlit_sky_render(ctypes.byref(params),
                                       ctypes.byref(handle),
                                       ctypes.byref(info), ctypes.byref(levels)))
    result = _struct_dict(info)
    result["daylight"] = _daylight_dict(levels)
    return Image(handle.value), result


# ---- solar -------------------------------------------------------------------
# The sun's position by NREL SPA, sunrise/transit/sunset, civil time and the
# table of places (module solar; docs/solar.md). Azimuths are from north
# towards east.


class _Datetime(_Struct):
    _c_name = "sunlit_datetime"
    _fields_ = [("size", ctypes.c_size_t),
                ("year", _c_int), ("month", _c_int), ("day", _c_int),
                ("hour", _c_int), ("minute", _c_int), ("second", _c_double),
                ("utc_offset_hours", _c_double)]


class _SolarParams(_Struct):
    _c_name = "sunlit_solar_params"
    _fields_ = [("size", ctypes.c_size_t),
                ("latitude_deg", _c_double), ("longitude_deg", _c_double),
                ("elevation_m", _c_double), ("pressure_mbar", _c_double),
                ("temperature_c", _c_double), ("delta_t_s", _c_double),
                ("delta_ut1_s", _c_double),
                ("atmos_refraction_deg", _c_double)]


class _SunPosition(_Struct):
    _c_name = "sunlit_sun_position"
    _fields_ = [("size", ctypes.c_size_t),
                ("zenith_deg", _c_double), ("azimuth_deg", _c_double),
                ("elevation_deg", _c_double),
                ("elevation_unrefracted_deg", _c_double),
                ("refraction_deg", _c_double),
                ("right_ascension_deg", _c_double),
                ("declination_deg", _c_double), ("hour_angle_deg", _c_double),
                ("geocentric_right_ascension_deg", _c_double),
                ("geocentric_declination_deg", _c_double),
                ("equation_of_time_min", _c_double),
                ("earth_sun_distance_au", _c_double),
                ("julian_day", _c_double)]


class _SunDay(_Struct):
    _c_name = "sunlit_sun_day"
    _fields_ = [("size", ctypes.c_size_t),
                ("kind", _c_int), ("sunrise_hours", _c_double),
                ("transit_hours", _c_double), ("sunset_hours", _c_double),
                ("transit_elevation_deg", _c_double),
                ("equation_of_time_min", _c_double)]


class _Location(_Struct):
    _c_name = "sunlit_location"
    _fields_ = [("size", ctypes.c_size_t),
                ("name", _c_char_p), ("country", _c_char_p),
                ("latitude_deg", _c_double), ("longitude_deg", _c_double),
                ("elevation_m", _c_double), ("utc_offset_hours", _c_double),
                ("time_zone", _c_char_p)]


class _TimeZoneOffset(_Struct):
    _c_name = "sunlit_time_zone_offset"
    _fields_ = [("size", ctypes.c_size_t),
                ("utc_offset_hours", _c_double), ("is_dst", _c_int),
                ("abbreviation", ctypes.c_char * 16), ("kind", _c_int)]


LOCAL_TIME_KINDS = {0: "unique", 1: "repeated", 2: "skipped"}


def _offset_dict(out):
    return {"utc_offset_hours": out.utc_offset_hours,
            "is_dst": bool(out.is_dst),
            "abbreviation": out.abbreviation.decode(),
            "kind": LOCAL_TIME_KINDS.get(out.kind, "unknown")}


def time_zone_offset_at(zone, unix_seconds):
    """The offset of IANA zone `zone` at a Unix time: a dict with
    utc_offset_hours, is_dst, abbreviation."""
    out = _TimeZoneOffset()
    _check(library().sunlit_time_zone_offset_at(
        str(zone).encode(), float(unix_seconds), ctypes.byref(out)))
    return _offset_dict(out)


def time_zone_localize(zone, year, month, day, hour=0, minute=0, second=0.0):
    """A local clock time in IANA zone `zone`: the offset dict of
    time_zone_offset_at plus kind ("unique", "repeated" or "skipped")."""
    time = _Datetime(year=year, month=month, day=day, hour=hour,
                     minute=minute, second=second)
    out = _TimeZoneOffset()
    _check(library().sunlit_time_zone_localize(
        str(zone).encode(), ctypes.byref(time), ctypes.byref(out)))
    return _offset_dict(out)


def _solar_dict(struct):
    return {name: getattr(struct, name) for name in _field_names(struct)}


def _to_datetime(time):
    """A _Datetime from an ISO 8601 string, an aware datetime.datetime or a
    dict of the sunlit_datetime fields."""
    out = _Datetime()
    if isinstance(time, (str, bytes)):
        text = time.encode() if isinstance(time, str) else time
        _check(library().sunlit_datetime_parse(text, ctypes.byref(out)))
        return out
    if isinstance(time, dict):
        for name in _field_names(_Datetime):
            if name in time:
                setattr(out, name, time[name])
        _check(library().sunlit_datetime_validate(ctypes.byref(out)))
        return out
    offset = time.utcoffset() if hasattr(time, "utcoffset") else None
    if offset is None:
        raise ValueError("a datetime without a time zone is ambiguous: give "
                         "tzinfo, or an ISO 8601 string with its offset")
    out.year, out.month, out.day = time.year, time.month, time.day
    out.hour, out.minute = time.hour, time.minute
    out.second = time.second + time.microsecond / 1e6
    out.utc_offset_hours = offset.total_seconds() / 3600.0
    _check(library().sunlit_datetime_validate(ctypes.byref(out)))
    return out


def parse_datetime(text):
    """Parse ISO 8601 ("2003-10-17T12:30:30-07:00") into a dict of year,
    month, day, hour, minute, second, utc_offset_hours."""
    return _solar_dict(_to_datetime(str(text)))


def format_datetime(time, second_decimals=0):
    """ISO 8601 text of a time (string, aware datetime or dict)."""
    buffer = ctypes.create_string_buffer(64)
    _check(library().sunlit_datetime_format(
        ctypes.byref(_to_datetime(time)), second_decimals, buffer,
        len(buffer)))
    return buffer.value.decode()


def julian_day(time):
    """Julian day (UT) of a time (string, aware datetime or dict)."""
    value = _c_double()
    _check(library().sunlit_datetime_to_julian_day(
        ctypes.byref(_to_datetime(time)), ctypes.byref(value)))
    return value.value


def datetime_from_julian_day(jd, utc_offset_hours=0.0):
    out = _Datetime()
    _check(library().sunlit_datetime_from_julian_day(
        float(jd), float(utc_offset_hours), ctypes.byref(out)))
    return _solar_dict(out)


def _solar_params(latitude_deg, longitude_deg, **options):
    params = _SolarParams()
    library().sunlit_solar_params_init(ctypes.byref(params))
    params.latitude_deg = float(latitude_deg)
    params.longitude_deg = float(longitude_deg)
    names = set(_field_names(_SolarParams))
    for name, value in options.items():
        if name not in names:
            raise TypeError("unknown solar parameter %r" % name)
        if value is not None:
            setattr(params, name, float(value))
    return params


def sun_position(time, latitude_deg, longitude_deg, **options):
    """The sun's topocentric position (NREL SPA) as a dict: zenith_deg,
    azimuth_deg (from north towards east), elevation_deg, declination_deg,
    hour_angle_deg, equation_of_time_min, ... time is an ISO 8601 string
    with its offset, an aware datetime or a dict; options are the other
    fields of sunlit_solar_params (elevation_m, pressure_mbar,
    temperature_c, delta_t_s, delta_ut1_s, atmos_refraction_deg)."""
    params = _solar_params(latitude_deg, longitude_deg, **options)
    out = _SunPosition()
    _check(library().sunlit_sun_position_compute(
        ctypes.byref(params), ctypes.byref(_to_datetime(time)),
        ctypes.byref(out)))
    return _solar_dict(out)


def sun_position_at_julian_day(jd, latitude_deg, longitude_deg, **options):
    params = _solar_params(latitude_deg, longitude_deg, **options)
    out = _SunPosition()
    _check(library().sunlit_sun_position_at_julian_day(
        ctypes.byref(params), float(jd), ctypes.byref(out)))
    return _solar_dict(out)


def sun_day(date, latitude_deg, longitude_deg, **options):
    """Sunrise, transit and sunset of the local date of `date` as fractional
    local hours; sunrise_hours and sunset_hours are None unless kind is
    'normal' (else 'polar_day' or 'polar_night')."""
    params = _solar_params(latitude_deg, longitude_deg, **options)
    out = _SunDay()
    _check(library().sunlit_sun_day_compute(
        ctypes.byref(params), ctypes.byref(_to_datetime(date)),
        ctypes.byref(out)))
    result = _solar_dict(out)
    result["kind"] = library().sunlit_sun_day_kind_name(out.kind).decode()
    if result["kind"] != "normal":
        result["sunrise_hours"] = result["sunset_hours"] = None
    return result


def _location_dict(location):
    result = _solar_dict(location)
    result["name"] = location.name.decode()
    result["country"] = location.country.decode()
    result["time_zone"] = (location.time_zone.decode()
                           if location.time_zone else None)
    return result


def locations():
    """The built-in places, a list of dicts (name, country, latitude_deg,
    longitude_deg, elevation_m, utc_offset_hours, time_zone)."""
    lib = library()
    result = []
    for index in range(lib.sunlit_location_count()):
        out = _Location()
        _check(lib.sunlit_location_get(index, ctypes.byref(out)))
        result.append(_location_dict(out))
    return result


def find_location(name):
    """A built-in place by name, ignoring case, spaces and punctuation."""
    out = _Location()
    _check(library().sunlit_location_find(str(name).encode(),
                                          ctypes.byref(out)))
    return _location_dict(out)


# ---- brdf ----------------------------------------------------------------------

BRDF_MODELS = {"lambert": 0, "ggx-conductor": 1, "ggx-dielectric": 2,
               "car-paint": 3}


class _BrdfModelParams(_Struct):
    _c_name = "sunlit_brdf_model_params"
    _fields_ = [("size", ctypes.c_size_t),
                ("model", _c_int), ("albedo_rgb", _c_double * 3),
                ("roughness", _c_double), ("ior_n", _c_double * 3),
                ("ior_k", _c_double * 3), ("ior", _c_double),
                ("coat_ior", _c_double), ("coat_roughness", _c_double),
                ("flake_rgb", _c_double * 3), ("flake_rgb_far", _c_double * 3),
                ("flake_roughness", _c_double), ("flake_weight", _c_double),
                ("pearlescent", _c_int)]


def brdf_model_params(model="lambert", **fields):
    """A sunlit_brdf_model_params with the library's defaults, the model
    named as in BRDF_MODELS and any field given by keyword (RGB fields take
    three numbers)."""
    params = _BrdfModelParams()
    library().sunlit_brdf_model_params_init(ctypes.byref(params))
    if model not in BRDF_MODELS:
        raise ValueError("unknown BRDF model %r (expected one of %s)"
                         % (model, ", ".join(BRDF_MODELS)))
    params.model = BRDF_MODELS[model]
    for name, value in fields.items():
        if not hasattr(params, name) or name == "model":
            raise ValueError("unknown BRDF model parameter %r" % name)
        current = getattr(params, name)
        if isinstance(current, ctypes.Array):
            setattr(params, name, (_c_double * 3)(*[float(v) for v in value]))
        elif isinstance(current, int):
            setattr(params, name, int(value))
        else:
            setattr(params, name, float(value))
    return params


def _vec3(values):
    return (_c_double * 3)(*[float(v) for v in values])


def brdf_directions_to_angles(wi, wo):
    """(sigma, theta, phi) in degrees of a pair of directions (local frame,
    normal +z), the paper's table coordinates."""
    s, t, f = _c_double(), _c_double(), _c_double()
    library().sunlit_brdf_directions_to_angles(
        _vec3(wi), _vec3(wo), ctypes.byref(s), ctypes.byref(t), ctypes.byref(f))
    return s.value, t.value, f.value


def brdf_angles_to_directions(sigma_deg, theta_deg, phi_deg):
    """(w_i, w_o) as numpy arrays for table coordinates in degrees."""
    wi, wo = (_c_double * 3)(), (_c_double * 3)()
    library().sunlit_brdf_angles_to_directions(sigma_deg, theta_deg, phi_deg,
                                               wi, wo)
    return np.array(wi[:]), np.array(wo[:])


def brdf_model_evaluate(params, wi, wo):
    """pi f_r (RGB) of an analytic model (see brdf_model_params)."""
    out = (_c_double * 3)()
    _check(library().sunlit_brdf_model_evaluate(ctypes.byref(params),
                                                _vec3(wi), _vec3(wo), out))
    return np.array(out[:])


def brdf_model_albedo(params, sigma_deg):
    out = (_c_double * 3)()
    _check(library().sunlit_brdf_model_albedo(ctypes.byref(params),
                                              float(sigma_deg), out))
    return np.array(out[:])


class Brdf(_Handle):
    """A sunlit_brdf table of pi f_r over (sigma, theta, phi). Build one with
    Brdf.create(sigma, theta, phi), Brdf.bake(model, resolution, **params),
    Brdf.load_ddr(path) or Brdf.load_merl(path, resolution)."""

    _destroy = "sunlit_brdf_destroy"

    @classmethod
    def create(cls, sigma_deg, theta_deg, phi_deg):
        axes = [np.ascontiguousarray(a, dtype=np.float64)
                for a in (sigma_deg, theta_deg, phi_deg)]
        handle = _c_void_p()
        _check(library().sunlit_brdf_create(
            len(axes[0]), axes[0].ctypes.data_as(_c_double_p),
            len(axes[1]), axes[1].ctypes.data_as(_c_double_p),
            len(axes[2]), axes[2].ctypes.data_as(_c_double_p),
            ctypes.byref(handle)))
        return cls(handle.value)

    @classmethod
    def bake(cls, model="lambert", resolution=32, **params):
        if isinstance(model, _BrdfModelParams):
            p = model
        else:
            p = brdf_model_params(model, **params)
        n = resolution if isinstance(resolution, (tuple, list)) else (resolution,) * 3
        handle = _c_void_p()
        _check(library().sunlit_brdf_bake(ctypes.byref(p), int(n[0]), int(n[1]),
                                          int(n[2]), ctypes.byref(handle)))
        return cls(handle.value)

    @classmethod
    def load_ddr(cls, path):
        handle = _c_void_p()
        _check(library().sunlit_brdf_load_ddr(_path_bytes(path),
                                              ctypes.byref(handle)))
        return cls(handle.value)

    @classmethod
    def load_merl(cls, path, resolution=32):
        n = resolution if isinstance(resolution, (tuple, list)) else (resolution,) * 3
        handle = _c_void_p()
        _check(library().sunlit_brdf_load_merl(_path_bytes(path), int(n[0]),
                                               int(n[1]), int(n[2]),
                                               ctypes.byref(handle)))
        return cls(handle.value)

    def axis(self, which):
        """Axis 0 (sigma), 1 (theta) or 2 (phi) in degrees, as numpy."""
        count = _c_int()
        _check(library().sunlit_brdf_axis_values(self._handle, which, None, 0,
                                                 ctypes.byref(count)))
        out = np.zeros(count.value)
        _check(library().sunlit_brdf_axis_values(
            self._handle, which, out.ctypes.data_as(_c_double_p), count.value,
            ctypes.byref(count)))
        return out

    @property
    def shape(self):
        lib = library()
        return tuple(lib.sunlit_brdf_axis_size(self._handle, a) for a in range(3))

    @property
    def memory_bytes(self):
        return library().sunlit_brdf_memory_bytes(self._handle)

    def values(self):
        """All nodes, an n_sigma x n_theta x n_phi x 3 array of pi f_r."""
        ns, nt, np_ = self.shape
        out = np.zeros((ns, nt, np_, 3))
        rgb = (_c_double * 3)()
        lib = library()
        for i in range(ns):
            for j in range(nt):
                for k in range(np_):
                    _check(lib.sunlit_brdf_get_value(self._handle, i, j, k, rgb))
                    out[i, j, k] = rgb[:]
        return out

    def set_values(self, values):
        """Replace every node (same shape as values()); prepares sampling."""
        flat = np.ascontiguousarray(values, dtype=np.float64).ravel()
        _check(library().sunlit_brdf_set_values(
            self._handle, flat.ctypes.data_as(_c_double_p), flat.size))

    def save_ddr(self, path):
        _check(library().sunlit_brdf_save_ddr(self._handle, _path_bytes(path)))

    def evaluate(self, wi, wo):
        out = (_c_double * 3)()
        library().sunlit_brdf_evaluate(self._handle, _vec3(wi), _vec3(wo), out)
        return np.array(out[:])

    def evaluate_angles(self, sigma_deg, theta_deg, phi_deg):
        out = (_c_double * 3)()
        library().sunlit_brdf_evaluate_angles(self._handle, sigma_deg, theta_deg,
                                              phi_deg, out)
        return np.array(out[:])

    def sample(self, wi, u1, u2):
        """(w_o, pdf_w, pi f_r) for uniform numbers u1, u2 in [0, 1)."""
        wo, value, pdf = (_c_double * 3)(), (_c_double * 3)(), _c_double()
        _check(library().sunlit_brdf_sample(self._handle, _vec3(wi), u1, u2, wo,
                                            ctypes.byref(pdf), value))
        return np.array(wo[:]), pdf.value, np.array(value[:])

    def pdf(self, wi, wo):
        pdf = _c_double()
        _check(library().sunlit_brdf_pdf(self._handle, _vec3(wi), _vec3(wo),
                                         ctypes.byref(pdf)))
        return pdf.value

    def albedo(self, sigma_deg):
        out = (_c_double * 3)()
        _check(library().sunlit_brdf_albedo(self._handle, float(sigma_deg), out))
        return np.array(out[:])

    def reciprocity_error(self):
        error = _c_double()
        _check(library().sunlit_brdf_reciprocity_error(self._handle,
                                                       ctypes.byref(error)))
        return error.value


# ---- correct -----------------------------------------------------------------
# The paper's two corrections of an underestimated sun (module correct;
# docs/correction.md): compensation to a sun:sky ratio, reconstruction from
# the CIE/IES model with a fitted sun, the best CIE type, sky pixels.

RATIO_MODES = {"fixed": 0, "ies": 1, "fitted": 2}


class _CompensationParams(_Struct):
    _c_name = "sunlit_compensation_params"
    _fields_ = [("size", ctypes.c_size_t),
                ("ratio_mode", _c_int), ("fixed_ratio", _c_double),
                ("sun_index", _c_int), ("day_of_year", _c_int),
                ("condition", _c_int), ("force", _c_int)]


class _Compensation(_Struct):
    _c_name = "sunlit_compensation"
    _fields_ = [("size", ctypes.c_size_t),
                ("sun_elevation_deg", _c_double), ("fixed_ratio", _c_double),
                ("ies_ratio", _c_double), ("target_ratio", _c_double),
                ("sky_illuminance_h_lx", _c_double),
                ("sources_illuminance_h_lx", _c_double),
                ("ratio_before", _c_double), ("scale", _c_double),
                ("already_met", _c_int),
                ("sun_flux_measured_lx", _c_double),
                ("sun_flux_corrected_lx", _c_double),
                ("sun_illuminance_h_measured_lx", _c_double),
                ("sun_illuminance_h_corrected_lx", _c_double),
                ("sources_illuminance_h_corrected_lx", _c_double),
                ("warnings", ctypes.c_uint),
                ("open_sky_fraction", _c_double),
                ("extraterrestrial_lx", _c_double),
                ("sun_clipped", _c_int), ("sun_index", _c_int),
                ("scene_kind", _c_int), ("scene_confidence", _c_double),
                ("sky_cie_type", _c_int), ("sky_ratio", _c_double),
                ("scale_asked", _c_double)]


class _SunFitParams(_Struct):
    _c_name = "sunlit_sun_fit_params"
    _fields_ = [("size", ctypes.c_size_t),
                ("hdri_azimuth_deg", _c_double), ("fit_time", _c_int),
                ("fit_azimuth", _c_int), ("window_hours", _c_double),
                ("elevation_tolerance_deg", _c_double)]


class _SunFit(_Struct):
    _c_name = "sunlit_sun_fit"
    _fields_ = [("size", ctypes.c_size_t),
                ("julian_day", _c_double),
                ("time_shift_minutes", _c_double), ("day_shift", _c_int),
                ("hdri_azimuth_deg", _c_double),
                ("model_elevation_deg", _c_double),
                ("model_azimuth_deg", _c_double),
                ("detected_elevation_deg", _c_double),
                ("detected_azimuth_image_deg", _c_double),
                ("detected_azimuth_world_deg", _c_double),
                ("residual_deg", _c_double),
                ("residual_before_deg", _c_double),
                ("azimuth_defined", _c_int), ("solutions", _c_int),
                ("window_max_elevation_deg", _c_double),
                ("window_min_elevation_deg", _c_double)]


class _SkyTypeFit(_Struct):
    _c_name = "sunlit_sky_type_fit"
    _fields_ = [("size", ctypes.c_size_t),
                ("best_type", _c_int), ("rms_log_error", _c_double * 15),
                ("zenith_map_value", _c_double * 15),
                ("pixels_used", _c_int64)]


class _SkyPixel(_Struct):
    _c_name = "sunlit_sky_pixel"
    _fields_ = [("size", ctypes.c_size_t),
                ("u", _c_double), ("v", _c_double),
                ("elevation_deg", _c_double), ("azimuth_deg", _c_double),
                ("sun_distance_deg", _c_double), ("score", _c_double)]


class _ReconstructionParams(_Struct):
    _c_name = "sunlit_reconstruction_params"
    _fields_ = [("size", ctypes.c_size_t),
                ("sky_u", _c_double),
                ("sky_v", _c_double), ("sky_radius_deg", _c_double),
                ("cie_type", _c_int), ("condition", _c_int),
                ("sun_index", _c_int), ("min_sun_distance_deg", _c_double),
                ("min_sky_elevation_deg", _c_double), ("force", _c_int)]


class _Reconstruction(_Struct):
    _c_name = "sunlit_reconstruction"
    _fields_ = [("size", ctypes.c_size_t),
                ("cie_type", _c_int),
                ("cie_rms_log_error", _c_double), ("day_of_year", _c_int),
                ("zenith_luminance_nits", _c_double),
                ("sky_u", _c_double), ("sky_v", _c_double),
                ("sky_elevation_deg", _c_double),
                ("sky_sun_distance_deg", _c_double),
                ("sky_relative_luminance", _c_double),
                ("sky_model_nits", _c_double), ("sky_map_value", _c_double),
                ("nits_per_unit_before", _c_double),
                ("nits_per_unit", _c_double),
                ("sun_flux_measured_lx", _c_double),
                ("sun_flux_corrected_lx", _c_double),
                ("sun_illuminance_h_measured_lx", _c_double),
                ("sun_illuminance_h_corrected_lx", _c_double),
                ("sky_illuminance_h_measured_lx", _c_double),
                ("sky_illuminance_h_model_lx", _c_double),
                ("scale", _c_double),
                ("warnings", ctypes.c_uint),
                ("open_sky_fraction", _c_double),
                ("sky_pixel_log_error", _c_double),
                ("sky_pixel_texture", _c_double),
                ("sun_clipped", _c_int),
                ("scale_model", _c_double), ("sun_index", _c_int),
                ("scene_kind", _c_int), ("scene_confidence", _c_double),
                ("sun_position_mismatch_deg", _c_double)]

_CORRECTION_WARNING_BITS = [1 << i for i in range(32)]


def _correction_warnings(flags):
    """The names of the sunlit_correction_warning flags set in flags."""
    lib = library()
    return [lib.sunlit_correction_warning_name(bit).decode()
            for bit in _CORRECTION_WARNING_BITS if flags & bit]


def correction_warning_text(name):
    """The sentence explaining a correction warning, by name."""
    lib = library()
    for bit in _CORRECTION_WARNING_BITS:
        if lib.sunlit_correction_warning_name(bit).decode() == name:
            return lib.sunlit_correction_warning_text(bit).decode()
    raise KeyError(name)


def _fit_dict(fit, solar, time):
    """The fit as a dict, with the fitted clock time ("time", "time_iso") and
    the model sun ("sun"): the library gives the Julian day, and these are
    the calls it makes itself (sunlit.h, sunlit_sun_fit)."""
    lib = library()
    result = _struct_dict(fit)
    clock = _Datetime()
    _check(lib.sunlit_datetime_from_julian_day(
        fit.julian_day, time.utc_offset_hours, ctypes.byref(clock)))
    sun = _SunPosition()
    _check(lib.sunlit_sun_position_at_julian_day(
        ctypes.byref(solar), fit.julian_day, ctypes.byref(sun)))
    result["time"] = _solar_dict(clock)
    result["time_iso"] = format_datetime(result["time"])
    result["sun"] = _solar_dict(sun)
    result["azimuth_defined"] = bool(fit.azimuth_defined)
    return result


def compensate(image, extraction, ratio=4.0, day_of_year=0,
               condition="clear", sun_index=-1, force=False):
    """The paper's compensation: scale the sources so sun_h = ratio x
    sky_h (never down). ratio is a number (the paper's 4), "ies" or
    "fitted" (the fitted CIE sky's own ratio); sun_index -1 takes the
    source detection marked as the sun. Only a daylight map is scaled
    (scene_kind; warning not_daylight otherwise) unless force."""
    params = _CompensationParams()
    library().sunlit_compensation_params_init(ctypes.byref(params))
    if isinstance(ratio, str):
        params.ratio_mode = RATIO_MODES[ratio]
    else:
        params.ratio_mode = RATIO_MODES["fixed"]
        params.fixed_ratio = float(ratio)
    params.day_of_year = int(day_of_year)
    params.condition = _condition_code(condition)
    params.sun_index = int(sun_index)
    params.force = int(bool(force))
    out = _Compensation()
    _check(library().sunlit_correct_compensate(
        image.handle, extraction.handle, ctypes.byref(params),
        ctypes.byref(out)))
    result = _struct_dict(out)
    result["scene_kind"] = scene_kind_name(out.scene_kind)
    result["already_met"] = bool(out.already_met)
    result["sun_clipped"] = bool(out.sun_clipped)
    result["warnings"] = _correction_warnings(out.warnings)
    return result


def scaled_sources(extraction, scale):
    """The extraction's sources (dicts) multiplied by scale."""
    lib = library()
    count = _c_int()
    _check(lib.sunlit_correct_scaled_sources(extraction.handle, float(scale),
                                             None, 0, ctypes.byref(count)))
    array = _struct_array(_Source, count.value)
    _check(lib.sunlit_correct_scaled_sources(extraction.handle, float(scale),
                                             array, count.value,
                                             ctypes.byref(count)))
    return [_source_dict(array[i]) for i in range(count.value)]


def _sun_fit_params(time, latitude_deg, longitude_deg, hdri_azimuth_deg=0.0,
                    fit=False, window_hours=12.0, **solar_options):
    """The fit's three inputs: (solar params, time, fit params)."""
    params = _SunFitParams()
    library().sunlit_sun_fit_params_init(ctypes.byref(params))
    solar = _solar_params(latitude_deg, longitude_deg, **solar_options)
    given = _to_datetime(time)
    params.hdri_azimuth_deg = float(hdri_azimuth_deg)
    params.fit_time = params.fit_azimuth = int(bool(fit))
    params.window_hours = float(window_hours)
    return solar, given, params


def fit_sun(direction, time, latitude_deg, longitude_deg,
            hdri_azimuth_deg=0.0, fit=True, window_hours=12.0,
            **solar_options):
    """Fit (fit=True) or compare the model sun with a detected direction in
    the panorama's frame; a dict with the fitted time (time_iso), the HDRI
    azimuth, residual_deg, the model sun, ..."""
    solar, given, params = _sun_fit_params(time, latitude_deg, longitude_deg,
                                           hdri_azimuth_deg, fit, window_hours,
                                           **solar_options)
    d = (_c_double * 3)(*[float(x) for x in direction])
    out = _SunFit()
    _check(library().sunlit_correct_fit_sun(
        ctypes.byref(solar), ctypes.byref(given), ctypes.byref(params), d,
        ctypes.byref(out)))
    return _fit_dict(out, solar, given)


def fit_sky_type(image, extraction, sun_elevation_deg, sun_azimuth_deg):
    """Rank the 15 CIE types on the open sky (sun in the panorama's
    frame): best_type, rms_log_error (list of 15), zenith_map_value."""
    out = _SkyTypeFit()
    _check(library().sunlit_correct_fit_sky_type(
        image.handle, extraction.handle, float(sun_elevation_deg),
        float(sun_azimuth_deg), ctypes.byref(out)))
    return _struct_dict(out)


def suggest_sky_pixels(image, extraction, cie_type, sun_elevation_deg,
                       sun_azimuth_deg, capacity=16):
    """Open-sky calibration pixels, best first (list of dicts: u, v,
    elevation_deg, azimuth_deg, sun_distance_deg, score)."""
    array = _struct_array(_SkyPixel, int(capacity))
    count = _c_int()
    _check(library().sunlit_correct_suggest_sky_pixels(
        image.handle, extraction.handle, int(cie_type),
        float(sun_elevation_deg), float(sun_azimuth_deg), array,
        int(capacity), ctypes.byref(count)))
    return [_struct_dict(array[i]) for i in range(count.value)]


def open_sky_points(image, extraction, sun_elevation_deg, sun_azimuth_deg):
    """The open-sky sample behind open_sky_fraction (sun in the panorama's
    frame): (points, best_type), points a float64 array of rows (u, v,
    open), open 1.0 for a pixel within a factor of 2 of the fitted CIE
    sky, 0.0 for a smooth, sky-coloured one that is not."""
    lib = library()
    count = ctypes.c_int64()
    best = _c_int()
    args = (image.handle, extraction.handle, float(sun_elevation_deg), float(sun_azimuth_deg))
    _check(lib.sunlit_correct_open_sky_points(*args, None, 0, ctypes.byref(count), None))
    points = np.zeros((count.value, 3), dtype=np.float64)
    _check(lib.sunlit_correct_open_sky_points(
        *args, points.ctypes.data_as(ctypes.POINTER(_c_double)), count.value,
        ctypes.byref(count), ctypes.byref(best)))
    return points[:count.value], best.value


def reconstruct(image, extraction, time, latitude_deg, longitude_deg,
                sky_pixel=None, hdri_azimuth_deg=0.0, fit=False,
                cie_type=0, condition="clear", window_hours=12.0,
                sky_radius_deg=1.0, min_sun_distance_deg=10.0,
                min_sky_elevation_deg=2.0, force=False, **solar_options):
    """The paper's reconstruction. sky_pixel (u, v) or None for the best
    suggested one; cie_type 0 for the best fitting one. A dict with
    sun_flux_measured_lx, sun_flux_corrected_lx, scale, nits_per_unit,
    the fit (fit: time_iso, hdri_azimuth_deg, residual_deg), scene_kind,
    sun_position_mismatch_deg, ... Only a daylight map is corrected (scale
    1 and warning not_daylight otherwise) unless force."""
    params = _ReconstructionParams()
    library().sunlit_reconstruction_params_init(ctypes.byref(params))
    solar, given, fit_params = _sun_fit_params(
        time, latitude_deg, longitude_deg, hdri_azimuth_deg, fit, window_hours,
        **solar_options)
    if sky_pixel is not None:
        params.sky_u, params.sky_v = float(sky_pixel[0]), float(sky_pixel[1])
    params.cie_type = int(cie_type)
    params.condition = _condition_code(condition)
    params.sky_radius_deg = float(sky_radius_deg)
    params.min_sun_distance_deg = float(min_sun_distance_deg)
    params.min_sky_elevation_deg = float(min_sky_elevation_deg)
    params.force = int(bool(force))
    out = _Reconstruction()
    fit_out = _SunFit()
    levels = _Daylight()
    _check(library().sunlit_correct_reconstruct(
        image.handle, extraction.handle, ctypes.byref(solar),
        ctypes.byref(given), ctypes.byref(fit_params), ctypes.byref(params),
        ctypes.byref(out), ctypes.byref(fit_out), ctypes.byref(levels)))
    result = _struct_dict(out)
    result["fit"] = _fit_dict(fit_out, solar, given)
    result["daylight"] = _daylight_dict(levels)
    result["sun_clipped"] = bool(out.sun_clipped)
    result["scene_kind"] = scene_kind_name(out.scene_kind)
    result["warnings"] = _correction_warnings(out.warnings)
    return result


# ---- what kind of panorama (module classify) ----------------------------------
# The classification the corrections follow (docs/correction.md, "What kind
# of panorama"): daylight with a sun, without, twilight, night, interior,
# studio, with its confidence and the evidence it rests on.

SCENE_KINDS = ("daylight_sun", "daylight_no_sun", "twilight", "night", "interior",
               "studio")


class _SceneClass(_Struct):
    _c_name = "sunlit_scene_class"
    _fields_ = [("size", ctypes.c_size_t), ("kind", _c_int),
                ("confidence", _c_double), ("evidence", ctypes.c_uint),
                ("sun_index", _c_int), ("sun_elevation_deg", _c_double),
                ("sun_core_radius_deg", _c_double), ("sun_contrast", _c_double),
                ("sun_clipped", _c_int), ("sun_cct_k", _c_double),
                ("sun_duv", _c_double), ("sun_expected_cct_k", _c_double),
                ("second_source_share", _c_double),
                ("sources_near_horizon", _c_int),
                ("open_sky_fraction", _c_double), ("sky_cie_type", _c_int),
                ("sky_cie_rms_log_error", _c_double), ("sky_cct_k", _c_double),
                ("sky_daylight_distance", _c_double),
                ("upper_lower_ratio", _c_double),
                ("sky_luminance_nits", _c_double), ("calibrated", _c_int),
                ("sources_share", _c_double), ("light_concentration", _c_double),
                ("median_over_mean", _c_double)]


_EVIDENCE_BITS = [1 << i for i in range(32)]


def scene_kind_name(kind):
    """The name of a sunlit_scene_kind value ("studio")."""
    name = library().sunlit_scene_kind_name(int(kind))
    return name.decode() if name else "unknown"


def _evidence_names(flags):
    lib = library()
    return [lib.sunlit_scene_evidence_name(bit).decode()
            for bit in _EVIDENCE_BITS if flags & bit]


def scene_evidence_text(name):
    """The sentence explaining one piece of evidence, by name."""
    lib = library()
    for bit in _EVIDENCE_BITS:
        found = lib.sunlit_scene_evidence_name(bit)
        if found is not None and found.decode() == name:
            return lib.sunlit_scene_evidence_text(bit).decode()
    raise KeyError(name)


def classify(image, extraction):
    """What kind of panorama `image` is (its extraction from detect): a dict
    of sunlit_scene_class's fields, kind as its name ("interior"), evidence
    as a list of names, the flags as bools."""
    out = _SceneClass()
    _check(library().sunlit_classify_scene(image.handle, extraction.handle,
                                           ctypes.byref(out)))
    result = _struct_dict(out)
    result["kind"] = scene_kind_name(out.kind)
    result["evidence"] = _evidence_names(out.evidence)
    result["sun_clipped"] = bool(out.sun_clipped)
    result["sources_near_horizon"] = bool(out.sources_near_horizon)
    result["calibrated"] = bool(out.calibrated)
    return result


_DECLARATIONS.update({
    "sunlit_scene_class_init": (None, [_struct_p("sunlit_scene_class")]),
    "sunlit_classify_scene": (_c_int, [_c_void_p, _c_void_p, _struct_p("sunlit_scene_class")]),
    "sunlit_scene_kind_name": (ctypes.c_char_p, [_c_int]),
    "sunlit_scene_evidence_name": (ctypes.c_char_p, [ctypes.c_uint]),
    "sunlit_scene_evidence_text": (ctypes.c_char_p, [ctypes.c_uint]),
})


# ---- environment -------------------------------------------------------------
# The in-memory environment a renderer lights a scene with (module
# environment; docs/rendering.md, "The environment"): the residual (or the
# map), what camera rays see, the parallel lights in world space and the
# panorama's importance sampler, built from an Image and an Extraction with
# no file in between (an Image.from_array of a packed Blender image works).

class _EnvironmentParams(_Struct):
    _c_name = "sunlit_environment_params"
    _fields_ = [("size", ctypes.c_size_t), ("rotation", _c_double * 9),
                ("strength", _c_double), ("use_extraction", _c_int),
                ("source_scale", _c_double), ("interpolation", _c_int)]


class _EnvironmentInfo(_Struct):
    _c_name = "sunlit_environment_info"
    _fields_ = [("size", ctypes.c_size_t), ("width", _c_int),
                ("height", _c_int), ("light_count", _c_int),
                ("uses_extraction", _c_int), ("nits_per_unit", _c_double),
                ("map_power", _c_double), ("lights_power", _c_double),
                ("camera_map_power", _c_double),
                ("changed_pixels", _c_int64),
                ("sampler_bytes", ctypes.c_size_t),
                ("total_bytes", ctypes.c_size_t)]


class _EnvironmentLight(_Struct):
    _c_name = "sunlit_environment_light"
    _fields_ = [("size", ctypes.c_size_t), ("direction", _c_double * 3),
                ("irradiance_rgb", _c_double * 3),
                ("cone_half_angle_deg", _c_double),
                ("solid_angle_sr", _c_double),
                ("radiance_rgb", _c_double * 3), ("power", _c_double),
                ("source_index", _c_int), ("is_sun", _c_int)]


_DECLARATIONS.update({
    "sunlit_environment_params_init": (None, [_struct_p("sunlit_environment_params")]),
    "sunlit_environment_rotation_z": (None, [_c_double, _c_double * 9]),
    "sunlit_equirect_remap": (_c_int, [_c_void_p, _c_double * 9, _c_double * 3, _c_int,
                                       _c_int, _c_int, ctypes.POINTER(_c_void_p)]),
    "sunlit_environment_create": (_c_int, [_c_void_p, _c_void_p,
                                           _struct_p("sunlit_environment_params"),
                                           ctypes.POINTER(_c_void_p)]),
    "sunlit_environment_destroy": (None, [_c_void_p]),
    "sunlit_environment_info_init": (None, [_struct_p("sunlit_environment_info")]),
    "sunlit_environment_get_info": (_c_int, [_c_void_p, _struct_p("sunlit_environment_info")]),
    "sunlit_environment_eval": (_c_int, [_c_void_p, _c_double * 3, _c_int,
                                         _c_double * 3]),
    "sunlit_environment_sample": (_c_int, [_c_void_p, _c_double, _c_double,
                                           _c_double * 3, _c_double * 3,
                                           _c_double_p]),
    "sunlit_environment_pdf": (_c_int, [_c_void_p, _c_double * 3,
                                        _c_double_p]),
    "sunlit_environment_light_init": (None, [_struct_p("sunlit_environment_light")]),
    "sunlit_environment_light_count": (_c_int, [_c_void_p]),
    "sunlit_environment_get_light": (_c_int, [_c_void_p, _c_int,
                                              _struct_p("sunlit_environment_light")]),
    "sunlit_environment_light_sample": (_c_int, [_c_void_p, _c_int, _c_double,
                                                 _c_double, _c_double * 3,
                                                 _c_double * 3, _c_double_p]),
    "sunlit_environment_light_eval": (_c_int, [_c_void_p, _c_int,
                                               _c_double * 3, _c_double * 3,
                                               _c_double_p]),
})


def environment_rotation_z(hdri_rotation_deg):
    """The world rotation (3 x 3, world = R @ image direction) of a panorama
    shown with Blender's Mapping node Z rotation hdri_rotation_deg (type
    Point): Rz(-theta), as world_hdri.world_direction turns directions."""
    r = (_c_double * 9)()
    library().sunlit_environment_rotation_z(float(hdri_rotation_deg), r)
    return np.array(r[:]).reshape(3, 3)


# sunlit_texture_interpolation, by Blender's names of an Environment
# Texture's interpolation.
ENVIRONMENT_INTERPOLATIONS = {"LINEAR": 0, "CLOSEST": 1, "CUBIC": 2, "SMART": 3}


def interpolation_code(name):
    """The library's code of an interpolation named as Blender names it."""
    try:
        return ENVIRONMENT_INTERPOLATIONS[str(name).upper()]
    except KeyError:
        raise ValueError("interpolation %r: expected one of %s"
                         % (name, ", ".join(sorted(ENVIRONMENT_INTERPOLATIONS)))) from None


def equirect_remap(image, linear, offset, interpolation="CLOSEST", size=None):
    """A new Image: `image` resampled into the world frame through a
    general Mapping node, each pixel the map at the image direction
    normalize(linear @ d + offset) of its world direction d
    (sunlit_equirect_remap); size (width, height), None for the map's.
    The caller closes it."""
    width, height = (0, 0) if size is None else (int(size[0]), int(size[1]))
    matrix = np.asarray(linear, dtype=np.float64)
    vector = np.asarray(offset, dtype=np.float64)
    if matrix.shape != (3, 3) or vector.shape != (3,):
        raise ValueError("linear must be 3 x 3 and offset 3 long, got %s and %s"
                         % (matrix.shape, vector.shape))
    handle = _c_void_p()
    _check(library().sunlit_equirect_remap(
        image.handle, (_c_double * 9)(*matrix.reshape(9)), (_c_double * 3)(*vector),
        interpolation_code(interpolation), width, height, ctypes.byref(handle)))
    return Image(handle.value)


def _environment_params_struct():
    params = _EnvironmentParams()
    library().sunlit_environment_params_init(ctypes.byref(params))
    return params


class Environment(_Handle):
    """A sunlit_environment: build it with Environment.create(image,
    extraction=None, rotation=..., strength=...). The image and the
    extraction may be closed afterwards: the environment copies what it
    needs."""

    _destroy = "sunlit_environment_destroy"

    @classmethod
    def create(cls, image, extraction=None, rotation=None,
               hdri_rotation_deg=None, strength=1.0, use_extraction=True,
               source_scale=1.0, interpolation="CLOSEST"):
        """rotation: a 3 x 3 matrix (world = R @ image direction), or
        hdri_rotation_deg, Blender's Mapping Z rotation; neither: identity.
        source_scale: the correction's scale for the lights.
        interpolation: the Environment Texture's, a name of
        ENVIRONMENT_INTERPOLATIONS (Closest, Linear, Cubic, Smart)."""
        params = _environment_params_struct()
        if rotation is not None and hdri_rotation_deg is not None:
            raise ValueError("give rotation or hdri_rotation_deg, not both")
        if hdri_rotation_deg is not None:
            rotation = environment_rotation_z(hdri_rotation_deg)
        if rotation is not None:
            matrix = np.asarray(rotation, dtype=np.float64)
            if matrix.shape != (3, 3):
                raise ValueError("rotation must be 3 x 3, got shape %s"
                                 % (matrix.shape,))
            params.rotation = (_c_double * 9)(*matrix.reshape(9))
        params.strength = float(strength)
        params.use_extraction = 1 if use_extraction else 0
        params.source_scale = float(source_scale)
        params.interpolation = interpolation_code(interpolation)
        handle = _c_void_p()
        _check(library().sunlit_environment_create(
            image.handle, extraction.handle if extraction is not None else None,
            ctypes.byref(params), ctypes.byref(handle)))
        return cls(handle.value)

    @property
    def info(self):
        info = _EnvironmentInfo()
        library().sunlit_environment_info_init(ctypes.byref(info))
        _check(library().sunlit_environment_get_info(self._handle,
                                                     ctypes.byref(info)))
        result = _struct_dict(info)
        result["uses_extraction"] = bool(result["uses_extraction"])
        return result

    def eval(self, direction, camera_ray=False):
        """RGB radiance along a world direction: lighting (the residual) or,
        with camera_ray, what the camera sees (the original map)."""
        rgb = (_c_double * 3)()
        _check(library().sunlit_environment_eval(
            self._handle, _vec3(direction), 1 if camera_ray else 0, rgb))
        return np.array(rgb[:])

    def sample(self, u1, u2):
        """(direction, rgb, pdf_w) drawn over luminance x solid angle."""
        d, rgb, pdf = (_c_double * 3)(), (_c_double * 3)(), _c_double()
        _check(library().sunlit_environment_sample(
            self._handle, float(u1), float(u2), d, rgb, ctypes.byref(pdf)))
        return np.array(d[:]), np.array(rgb[:]), pdf.value

    def pdf(self, direction):
        pdf = _c_double()
        _check(library().sunlit_environment_pdf(
            self._handle, _vec3(direction), ctypes.byref(pdf)))
        return pdf.value

    @property
    def lights(self):
        """The parallel lights, world frame (list of dicts)."""
        lib = library()
        result = []
        for i in range(lib.sunlit_environment_light_count(self._handle)):
            light = _EnvironmentLight()
            lib.sunlit_environment_light_init(ctypes.byref(light))
            _check(lib.sunlit_environment_get_light(self._handle, i,
                                                    ctypes.byref(light)))
            item = _struct_dict(light)
            item["is_sun"] = bool(item["is_sun"])
            result.append(item)
        return result

    def light_sample(self, index, u1, u2):
        """(direction, weight_rgb, pdf_w) in light `index`'s cone; pdf_w 0
        for a delta light, whose weight is its irradiance."""
        d, w, pdf = (_c_double * 3)(), (_c_double * 3)(), _c_double()
        _check(library().sunlit_environment_light_sample(
            self._handle, int(index), float(u1), float(u2), d, w,
            ctypes.byref(pdf)))
        return np.array(d[:]), np.array(w[:]), pdf.value

    def light_eval(self, index, direction):
        """(radiance_rgb, pdf_w) of light `index` along a direction."""
        rgb, pdf = (_c_double * 3)(), _c_double()
        _check(library().sunlit_environment_light_eval(
            self._handle, int(index), _vec3(direction), rgb,
            ctypes.byref(pdf)))
        return np.array(rgb[:]), pdf.value


# ---- devices, reference counts and caller buffers ----------------------------
# The device handle (its threads and Embree device), sky renders on it,
# reference counts of images and BRDF tables, and images from and to numpy
# arrays through the library's buffer calls (sunlit.h "devices and threads"
# and "images"; docs/rendering.md "Devices and threads").

_c_size_t = ctypes.c_size_t


class _DeviceParams(_Struct):
    _c_name = "sunlit_device_params"
    _fields_ = [("size", _c_size_t), ("thread_count", _c_int)]


_DEVICE_DECLARATIONS = {
    "sunlit_device_params_init": (None, [_struct_p("sunlit_device_params")]),
    "sunlit_device_create": (_c_int, [_struct_p("sunlit_device_params"),
                                      ctypes.POINTER(_c_void_p)]),
    "sunlit_device_destroy": (None, [_c_void_p]),
    "sunlit_device_thread_count": (_c_int, [_c_void_p]),
    "sunlit_device_init_embree": (_c_int, [_c_void_p]),
    "sunlit_device_has_embree": (_c_int, [_c_void_p]),
    "sunlit_device_last_error": (_c_char_p, [_c_void_p,
                                             ctypes.POINTER(_c_int)]),
    "sunlit_device_clear_error": (None, [_c_void_p]),
    "sunlit_sky_render_on": (_c_int, [_c_void_p, _struct_p("sunlit_sky_render_params"),
                                      ctypes.POINTER(_c_void_p),
                                      _struct_p("sunlit_sky_render_info"),
                                      _struct_p("sunlit_daylight")]),
    "sunlit_image_retain": (None, [_c_void_p]),
    "sunlit_image_release": (None, [_c_void_p]),
    "sunlit_image_reference_count": (_c_int, [_c_void_p]),
    "sunlit_brdf_retain": (None, [_c_void_p]),
    "sunlit_brdf_release": (None, [_c_void_p]),
    "sunlit_brdf_reference_count": (_c_int, [_c_void_p]),
    "sunlit_image_create_from_buffer": (_c_int, [_c_int, _c_int, _c_int,
                                                 _c_size_t, _c_int, _c_void_p,
                                                 ctypes.POINTER(_c_void_p)]),
    "sunlit_image_copy_to_buffer": (_c_int, [_c_void_p, _c_int, _c_size_t,
                                             _c_int, _c_void_p, _c_size_t,
                                             ctypes.POINTER(_c_size_t)]),
}


class Device(_Handle):
    """A sunlit_device: a pool of thread_count threads (0 = one per online
    processor, the caller's included) and an Embree device made when first
    needed. Scenes and renders are made on a device; its last error is kept
    on it as well as on the failing thread."""

    _destroy = "sunlit_device_destroy"

    def __init__(self, thread_count=0):
        params = _DeviceParams()
        library().sunlit_device_params_init(ctypes.byref(params))
        params.thread_count = int(thread_count)
        handle = _c_void_p()
        _check(library().sunlit_device_create(ctypes.byref(params),
                                              ctypes.byref(handle)))
        super().__init__(handle.value)

    @property
    def thread_count(self):
        return library().sunlit_device_thread_count(self._handle)

    def init_embree(self):
        """Create the Embree device now rather than on first use."""
        _check(library().sunlit_device_init_embree(self._handle))

    @property
    def has_embree(self):
        return bool(library().sunlit_device_has_embree(self._handle))

    @property
    def last_error(self):
        """(status name, message) of the last failure recorded on the
        device, on whichever thread it happened; ("SUNLIT_OK", "") if none."""
        status = _c_int()
        text = library().sunlit_device_last_error(self._handle,
                                                  ctypes.byref(status))
        return (library().sunlit_status_name(status.value).decode(),
                text.decode(errors="replace"))

    def clear_error(self):
        library().sunlit_device_clear_error(self._handle)

    def render_sky(self, **options):
        """render_sky() on this device's threads: the same options but
        `threads` (the device decides), the same (Image, info) and the same
        pixels, bit for bit."""
        params = _sky_render_params(options, "Device.render_sky", {"threads"})
        handle = _c_void_p()
        info = _SkyRenderInfo()
        levels = _Daylight()
        _check(library().sunlit_sky_render_on(self._handle,
                                              ctypes.byref(params),
                                              ctypes.byref(handle),
                                              ctypes.byref(info),
                                              ctypes.byref(levels)))
        result = _struct_dict(info)
        result["daylight"] = _daylight_dict(levels)
        return Image(handle.value), result


def reference_count(handle):
    """References held on an Image or a Brdf (for tests and diagnostics)."""
    function = ("sunlit_brdf_reference_count" if isinstance(handle, Brdf)
                else "sunlit_image_reference_count")
    return getattr(library(), function)(handle.handle)


def _buffer_view(array, writable):
    """How the library sees a numpy array of pixels: (array, pointer,
    row_stride_bytes, flipped, channels). An H x W x C (or H x W grey)
    float32 array whose pixels are contiguous (channel stride 4 bytes, pixel
    stride C * 4) is passed as it is, whatever its row stride: a padded or
    cropped view, or one with rows reversed (a negative stride is passed as
    the last row's address, a positive stride and the flip inverted). Any
    other array is converted once (np.ascontiguousarray) when reading, and
    refused when writing."""
    array = np.asarray(array)
    if array.ndim == 2:
        array = array[:, :, np.newaxis]
    if array.ndim != 3:
        raise ValueError("expected an H x W x C or H x W array, got shape %s"
                         % (array.shape,))
    height, width, channels = array.shape
    item = 4
    usable = (array.dtype == np.float32
              and (channels == 1 or array.strides[2] == item)
              and (width == 1 or array.strides[1] == channels * item)
              and array.strides[0] % item == 0 and array.strides[0] != 0
              and abs(array.strides[0]) >= width * channels * item)
    if not usable:
        if writable:
            raise ValueError(
                "the output array must be float32 with contiguous pixels "
                "(strides (row, %d, 4)); got %s with strides %s"
                % (channels * item, array.dtype, array.strides))
        array = np.ascontiguousarray(array, dtype=np.float32)
    if writable and not array.flags.writeable:
        raise ValueError("the output array is read-only")
    pointer = array.ctypes.data
    stride = array.strides[0]
    flipped = False
    if height == 1:
        stride = width * channels * item
    elif stride < 0:
        pointer += (height - 1) * stride
        stride = -stride
        flipped = True
    return array, pointer, stride, flipped, channels


def image_from_buffer(array, flip_vertical=False, nits_per_unit=None):
    """A new Image from an H x W x C float array (C = 1, 3 or 4: grey
    replicated, alpha dropped), copied once by the library from the array's
    own memory and row stride. flip_vertical=True: the array's first row is
    the image's bottom row, as Blender's image pixels are:

        flat = np.empty(w * h * 4, np.float32); blender_image.pixels.foreach_get(flat)
        image = image_from_buffer(flat.reshape(h, w, 4), flip_vertical=True)
    """
    array, pointer, stride, flipped, channels = _buffer_view(array, False)
    height, width = array.shape[0], array.shape[1]
    handle = _c_void_p()
    _check(library().sunlit_image_create_from_buffer(
        width, height, channels, stride, int(bool(flip_vertical) != flipped),
        pointer, ctypes.byref(handle)))
    image = Image(handle.value)
    if nits_per_unit is not None:
        image.nits_per_unit = nits_per_unit
    return image


def image_to_buffer(image, channels=4, flip_vertical=False, out=None):
    """The image's pixels as an H x W x channels float32 array (channels 3,
    or 4 with alpha 1), written by the library straight into `out` when
    given (any float32 array of that shape with contiguous pixels, padded or
    row-reversed views included), else into a new array. flip_vertical=True
    writes the bottom row first (Blender's order)."""
    height, width = image.height, image.width
    if out is None:
        out = np.empty((height, width, channels), dtype=np.float32)
    if out.shape != (height, width, channels):
        raise ValueError("out has shape %s, expected %s"
                         % (out.shape, (height, width, channels)))
    _, pointer, stride, flipped, _ = _buffer_view(out, True)
    capacity = (height - 1) * stride + width * channels * 4
    _check(library().sunlit_image_copy_to_buffer(
        image.handle, channels, stride, int(bool(flip_vertical) != flipped),
        pointer, capacity, None))
    return out


# ---- textures and shading programs (module shading) ---------------------------
# Image textures and the register programs that make a material's inputs
# vary over the surface (sunlit.h "textures and shading programs"; the
# add-on's compiler from Blender node graphs is materials/compile.py). Enum
# names are the header's without their prefix, in lower case with hyphens.

TEXTURE_COLORSPACES = {"srgb": 0, "linear": 1, "data": 2}
TEXTURE_ALPHA_MODES = {"straight": 0, "premultiplied": 1, "channel-packed": 2,
                       "ignore": 3}
TEXTURE_INTERPOLATIONS = {"linear": 0, "closest": 1, "cubic": 2, "smart": 3}
TEXTURE_EXTENSIONS = {"repeat": 0, "extend": 1, "clip": 2, "mirror": 3}
SHADER_INPUTS = {"position": 0, "normal": 1, "geometric-normal": 2,
                 "incoming": 3, "uv": 4, "object": 5, "generated": 6,
                 "backfacing": 7, "object-normal": 8}
SHADER_OPCODES = {name: number for number, name in enumerate((
    "constant", "input", "attribute", "image", "math", "vector-math",
    "mix-color", "mix-linear", "swizzle", "color-model", "hue-saturation",
    "bright-contrast", "gamma", "invert", "map-range", "clamp", "color-ramp",
    "curves", "normal-map", "fresnel", "layer-weight", "mapping", "checker",
    "gradient", "noise", "voronoi", "wave", "brick", "musgrave", "bump", "tangent"))}
# sunlit_math_operation, sunlit_vector_math_operation and sunlit_blend_mode:
# the names are Blender's own operation and blend identifiers (lower case,
# hyphens), in the header's order.
MATH_OPERATIONS = {name: number for number, name in enumerate((
    "add", "subtract", "multiply", "divide", "multiply-add", "power",
    "logarithm", "sqrt", "inverse-sqrt", "absolute", "exponent", "minimum",
    "maximum", "less-than", "greater-than", "sign", "compare", "smooth-min",
    "smooth-max", "round", "floor", "ceil", "trunc", "fract", "modulo",
    "floored-modulo", "wrap", "snap", "pingpong", "sine", "cosine", "tangent",
    "arcsine", "arccosine", "arctangent", "arctan2", "sinh", "cosh", "tanh",
    "radians", "degrees"))}
VECTOR_MATH_OPERATIONS = {name: number for number, name in enumerate((
    "add", "subtract", "multiply", "divide", "multiply-add", "cross-product",
    "project", "reflect", "refract", "faceforward", "dot-product", "distance",
    "length", "scale", "normalize", "absolute", "power", "sign", "minimum",
    "maximum", "floor", "ceil", "fraction", "modulo", "wrap", "snap", "sine",
    "cosine", "tangent"))}
BLEND_MODES = {name: number for number, name in enumerate((
    "mix", "darken", "multiply", "burn", "lighten", "screen", "dodge", "add",
    "overlay", "soft-light", "linear-light", "difference", "exclusion",
    "subtract", "divide", "hue", "saturation", "color", "value"))}
MESH_ATTRIBUTE_KINDS = {"generic": 0, "tangent": 1}

# sunlit_shader_program's limits (sunlit.h).
SHADER_MAX_OPS, SHADER_MAX_REGISTERS = 65536, 1024


class _TextureParams(_Struct):
    _c_name = "sunlit_texture_params"
    _fields_ = [("size", _c_size_t), ("path", _c_char_p),
                ("width", _c_int), ("height", _c_int), ("channels", _c_int),
                ("bits_per_channel", _c_int), ("pixels", _c_void_p),
                ("colorspace", _c_int), ("alpha", _c_int)]


class _TextureInfo(_Struct):
    _c_name = "sunlit_texture_info"
    _fields_ = [("size", _c_size_t), ("width", _c_int), ("height", _c_int),
                ("channels", _c_int), ("bits_per_channel", _c_int),
                ("image_bytes", _c_int64)]


class _ShaderOp(_Struct):
    """Mirror of sunlit_shader_op (the program's array's stride is its
    size)."""
    _c_name = "sunlit_shader_op"
    _fields_ = [("size", _c_size_t), ("opcode", ctypes.c_int32), ("mode", ctypes.c_int32),
                ("out", ctypes.c_int32), ("in", ctypes.c_int32 * 4),
                ("resource", ctypes.c_int32), ("constant", ctypes.c_float * 4)]


class _ShaderProgram(_Struct):
    _c_name = "sunlit_shader_program"
    _fields_ = [("size", _c_size_t), ("ops", _c_void_p), ("op_count", _c_int),
                ("register_count", _c_int), ("textures", _c_void_p),
                ("texture_count", _c_int), ("attribute_names", _c_void_p),
                ("attribute_count", _c_int), ("data", _c_void_p),
                ("data_count", _c_int64), ("bump_filter_width", _c_double)]


class _ShadingPoint(_Struct):
    _c_name = "sunlit_shading_point"
    _fields_ = [("size", _c_size_t), ("position", _c_double * 3),
                ("normal", _c_double * 3), ("geometric_normal", _c_double * 3),
                ("incoming", _c_double * 3), ("uv", _c_double * 2),
                ("object_position", _c_double * 3), ("generated", _c_double * 3),
                ("object_normal", _c_double * 3), ("backfacing", _c_int),
                ("attributes", _c_void_p), ("tangents", _c_void_p)]


class _MeshAttribute(_Struct):
    _c_name = "sunlit_mesh_attribute"
    _fields_ = [("size", _c_size_t), ("name", _c_char_p), ("kind", _c_int),
                ("components", _c_int), ("mode", _c_int), ("data", _c_void_p)]


_DECLARATIONS.update({
    "sunlit_texture_params_init": (None, [_struct_p("sunlit_texture_params")]),
    "sunlit_texture_create": (_c_int, [_struct_p("sunlit_texture_params"),
                                       ctypes.POINTER(_c_void_p)]),
    "sunlit_texture_destroy": (None, [_c_void_p]),
    "sunlit_texture_retain": (None, [_c_void_p]),
    "sunlit_texture_release": (None, [_c_void_p]),
    "sunlit_texture_lookup": (_c_int, [_c_void_p, _c_double, _c_double, _c_int,
                                       _c_int, _c_double * 4]),
    "sunlit_texture_info_init": (None, [_struct_p("sunlit_texture_info")]),
    "sunlit_texture_get_info": (_c_int, [_c_void_p, _struct_p("sunlit_texture_info")]),
    "sunlit_texture_cache_memory": (_c_int, [ctypes.POINTER(_c_int64)]),
    "sunlit_shader_program_init": (None, [_struct_p("sunlit_shader_program")]),
    "sunlit_shader_create": (_c_int, [_struct_p("sunlit_shader_program"),
                                      ctypes.POINTER(_c_void_p)]),
    "sunlit_shader_destroy": (None, [_c_void_p]),
    "sunlit_shader_retain": (None, [_c_void_p]),
    "sunlit_shader_release": (None, [_c_void_p]),
    "sunlit_shading_point_init": (None, [_struct_p("sunlit_shading_point")]),
    "sunlit_shader_evaluate": (_c_int, [_c_void_p, _struct_p("sunlit_shading_point"),
                                        _c_double_p, _c_int]),
    "sunlit_mesh_attribute_init": (None, [_struct_p("sunlit_mesh_attribute")]),
})


def _enum_value(table, value, what):
    """The number of an enum given by name (or already as its number)."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        if int(value) not in table.values():
            raise ValueError("%s %d is not one of %s" % (what, value,
                                                         sorted(table.values())))
        return int(value)
    if value not in table:
        raise ValueError("unknown %s %r (expected one of %s)"
                         % (what, value, ", ".join(table)))
    return table[value]


class Texture(_Handle):
    """A sunlit_texture: an image file read on demand through OpenImageIO's
    texture cache, or pixels in memory (copied at creation):

        Texture.load("paint.png", colorspace="srgb")
        Texture.from_pixels(rgba)   # H x W x C, float32 or uint8, BOTTOM row first

    colorspace: "srgb" (decoded after interpolation), "linear" or "data";
    alpha: "straight", "premultiplied", "channel-packed" or "ignore"
    (Blender's image alpha modes)."""

    _destroy = "sunlit_texture_destroy"

    def __init__(self, path=None, pixels=None, colorspace="srgb", alpha="straight"):
        if (path is None) == (pixels is None):
            raise ValueError("a Texture needs a path or pixels (one of them)")
        params = _TextureParams()
        library().sunlit_texture_params_init(ctypes.byref(params))
        params.colorspace = _enum_value(TEXTURE_COLORSPACES, colorspace,
                                        "texture colour space")
        params.alpha = _enum_value(TEXTURE_ALPHA_MODES, alpha, "texture alpha mode")
        keep = None
        if path is not None:
            params.path = _path_bytes(path)
        else:
            keep = self._pixel_array(pixels)
            params.height, params.width, params.channels = keep.shape
            params.bits_per_channel = 8 if keep.dtype == np.uint8 else 32
            params.pixels = keep.ctypes.data
        handle = _c_void_p()
        _check(library().sunlit_texture_create(ctypes.byref(params),
                                               ctypes.byref(handle)))
        del keep  # the library copied the pixels
        super().__init__(handle.value)
        self.path = os.fspath(path) if path is not None else None

    @staticmethod
    def _pixel_array(pixels):
        """H x W x C (C 1..4; H x W is grey) as uint8 (kept 8-bit) or
        float32, C-contiguous."""
        a = np.asarray(pixels)
        if a.ndim == 2:
            a = a[:, :, np.newaxis]
        if a.ndim != 3 or not 1 <= a.shape[2] <= 4 or a.shape[0] < 1 or a.shape[1] < 1:
            raise ValueError("texture pixels must be H x W x C with C in 1..4, got "
                             "shape %s" % (a.shape,))
        if a.dtype == np.uint8:
            return np.ascontiguousarray(a)
        if a.dtype.kind not in "fiu":
            raise ValueError("texture pixels must be uint8 or real numbers, got %s"
                             % a.dtype)
        return np.ascontiguousarray(a, dtype=np.float32)

    @classmethod
    def load(cls, path, colorspace="srgb", alpha="straight"):
        return cls(path=path, colorspace=colorspace, alpha=alpha)

    @classmethod
    def from_pixels(cls, pixels, colorspace="srgb", alpha="straight"):
        return cls(pixels=pixels, colorspace=colorspace, alpha=alpha)

    def lookup(self, u, v, interpolation="linear", extension="repeat"):
        """The RGBA an Image Texture node outputs at Blender's (u, v) (v = 0
        the bottom row)."""
        out = (_c_double * 4)()
        _check(library().sunlit_texture_lookup(
            self._handle, float(u), float(v),
            _enum_value(TEXTURE_INTERPOLATIONS, interpolation, "interpolation"),
            _enum_value(TEXTURE_EXTENSIONS, extension, "extension"), out))
        return np.array(out[:])

    @property
    def info(self):
        """{width, height, channels, bits_per_channel, image_bytes} as the
        texture cache stores the image."""
        info = _TextureInfo()
        library().sunlit_texture_info_init(ctypes.byref(info))
        _check(library().sunlit_texture_get_info(self._handle, ctypes.byref(info)))
        return _struct_dict(info)


def texture_cache_memory():
    """Bytes the shared texture cache holds now."""
    now = _c_int64()
    _check(library().sunlit_texture_cache_memory(ctypes.byref(now)))
    return now.value


class ShaderOp:
    """One op of a shading program (sunlit_shader_op): opcode by name
    (SHADER_OPCODES) or number, the register written, up to four registers
    read (-1: none, read as zero), the opcode's mode, resource index and
    four float constants, each as sunlit.h documents it at the opcode."""

    __slots__ = ("opcode", "out", "inputs", "mode", "resource", "constant")

    def __init__(self, opcode, out, inputs=(), mode=0, resource=0,
                 constant=(0.0, 0.0, 0.0, 0.0)):
        self.opcode = _enum_value(SHADER_OPCODES, opcode, "shader opcode")
        self.out = int(out)
        inputs = tuple(int(r) for r in inputs)
        if len(inputs) > 4:
            raise ValueError("a shader op reads at most 4 registers, got %d" % len(inputs))
        self.inputs = inputs + (-1,) * (4 - len(inputs))
        self.mode = int(mode)
        self.resource = int(resource)
        constant = tuple(float(c) for c in constant)
        if len(constant) > 4:
            raise ValueError("a shader op has 4 constants, got %d" % len(constant))
        self.constant = constant + (0.0,) * (4 - len(constant))

    def key(self):
        """The op as a tuple of numbers (equal ops, equal keys)."""
        return (self.opcode, self.mode, self.out, self.inputs, self.resource,
                self.constant)

    def __repr__(self):
        name = next(n for n, v in SHADER_OPCODES.items() if v == self.opcode)
        return ("ShaderOp(%r, out=%d, inputs=%s, mode=%d, resource=%d, constant=%s)"
                % (name, self.out, self.inputs, self.mode, self.resource,
                   self.constant))


def _as_shader_op(op):
    if isinstance(op, ShaderOp):
        return op
    if isinstance(op, dict):
        return ShaderOp(**op)
    return ShaderOp(*op)


class Shader(_Handle):
    """A compiled sunlit_shader from a list of ops (ShaderOp, or their
    argument tuples or dicts), the Textures its IMAGE ops read by index
    (kept alive here and retained by the library), the names of the mesh
    attributes its ATTRIBUTE and NORMAL_MAP ops read by index ("" = the
    mesh's default UV map), and the float data of its ramps and curves.
    register_count defaults to one past the highest register used. The
    library checks every op and names the first bad one."""

    _destroy = "sunlit_shader_destroy"

    def __init__(self, ops, textures=(), attribute_names=(), data=None,
                 register_count=None, bump_filter_width=1.0):
        ops = [_as_shader_op(op) for op in ops]
        if register_count is None:
            used = [op.out for op in ops] + [r for op in ops for r in op.inputs]
            register_count = max(used, default=0) + 1
        array = _struct_array(_ShaderOp, len(ops))
        for slot, op in zip(array, ops):
            slot.opcode, slot.mode, slot.out = op.opcode, op.mode, op.out
            slot.resource = op.resource
            # "in" is a Python keyword: the field is set by name.
            setattr(slot, "in", (ctypes.c_int32 * 4)(*op.inputs))
            slot.constant = (ctypes.c_float * 4)(*op.constant)
        textures = list(textures)
        texture_handles = (_c_void_p * max(len(textures), 1))(
            *[t.handle.value for t in textures])
        names = [name.encode("utf-8") if isinstance(name, str) else bytes(name)
                 for name in attribute_names]
        name_pointers = (_c_char_p * max(len(names), 1))(*names)
        values = np.ascontiguousarray(data if data is not None else [], dtype=np.float32)
        values = values.reshape(-1)
        program = _ShaderProgram()
        library().sunlit_shader_program_init(ctypes.byref(program))
        program.ops, program.op_count = ctypes.addressof(array), len(ops)
        program.register_count = int(register_count)
        program.textures = ctypes.addressof(texture_handles)
        program.texture_count = len(textures)
        program.attribute_names = ctypes.addressof(name_pointers)
        program.attribute_count = len(names)
        program.data = values.ctypes.data if values.size else None
        program.data_count = values.size
        program.bump_filter_width = float(bump_filter_width)
        handle = _c_void_p()
        _check(library().sunlit_shader_create(ctypes.byref(program),
                                              ctypes.byref(handle)))
        super().__init__(handle.value)
        self.ops = ops
        self.textures = textures  # the Python objects outlive the program
        self.attribute_names = [n.decode("utf-8") for n in names]
        self.register_count = int(register_count)

    def evaluate(self, point=None, **fields):
        """Run the program at a shading point and return its registers as a
        register_count x 4 float64 array. The point is a dict (or keywords)
        of sunlit_shading_point's fields: position, normal,
        geometric_normal, incoming, uv, object_position, generated,
        object_normal (sequences), backfacing (bool), attributes and
        tangents (attribute_count x 4 arrays, or None: zeros)."""
        values = dict(point or {}, **fields)
        p = _ShadingPoint()
        library().sunlit_shading_point_init(ctypes.byref(p))
        keep = []
        for name, value in values.items():
            if name in ("attributes", "tangents"):
                if value is None:
                    continue
                a = np.ascontiguousarray(value, dtype=np.float64).reshape(-1, 4)
                if a.shape[0] != len(self.attribute_names):
                    raise ValueError("%s has %d rows; the program has %d attributes"
                                     % (name, a.shape[0], len(self.attribute_names)))
                keep.append(a)
                setattr(p, name, a.ctypes.data)
            elif name == "backfacing":
                p.backfacing = int(bool(value))
            elif name != "size" and hasattr(p, name):
                current = getattr(p, name)
                v = np.asarray(value, dtype=np.float64).reshape(-1)
                if v.size != len(current):
                    raise ValueError("shading point %s needs %d values, got %d"
                                     % (name, len(current), v.size))
                setattr(p, name, type(current)(*v))
            else:
                raise TypeError("unknown shading point field %r" % name)
        registers = np.zeros((self.register_count, 4), dtype=np.float64)
        _check(library().sunlit_shader_evaluate(
            self._handle, ctypes.byref(p),
            registers.ctypes.data_as(_c_double_p), self.register_count))
        del keep
        return registers


# ---- materials (module material) ---------------------------------------------
# Declared here rather than in _DECLARATIONS above so this section stays in one
# place; library() declares them with the rest (it runs after import).

MATERIAL_TYPES = {"lambert": 0, "conductor": 1, "dielectric": 2,
                  "thin-glass": 3, "coat": 4, "mix": 5, "emission": 6,
                  "table": 7, "disney-diffuse": 8, "add": 9, "sheen-3x": 10,
                  "holdout": 11}
# sunlit_fresnel_model: a CONDUCTOR's fresnel_schlick field.
FRESNEL_MODELS = {"complex": 0, "schlick": 1, "principled-3x": 2}
METALS = {"aluminium": 0, "chromium": 1, "gold": 2, "silver": 3, "copper": 4}
MATERIAL_REFLECTION, MATERIAL_TRANSMISSION, MATERIAL_DELTA = 1, 2, 4
_MATERIAL_FLAGS = {"material-reflection": MATERIAL_REFLECTION,
                   "material-transmission": MATERIAL_TRANSMISSION,
                   "material-delta": MATERIAL_DELTA}


class _MaterialParams(_Struct):
    """Mirror of sunlit_material_params (size first, set by its _init)."""
    _c_name = "sunlit_material_params"
    _fields_ = [("size", ctypes.c_size_t), ("type", _c_int),
                ("color_rgb", _c_double * 3), ("tint_rgb", _c_double * 3),
                ("roughness", _c_double),
                ("ior", _c_double), ("ior_n", _c_double * 3),
                ("ior_k", _c_double * 3), ("fresnel_schlick", _c_int),
                ("base", _c_void_p), ("second", _c_void_p),
                ("mix_weight", _c_double), ("table", _c_void_p),
                ("emission_rgb", _c_double * 3),
                ("color_input", _c_int), ("tint_input", _c_int),
                ("roughness_input", _c_int), ("mix_weight_input", _c_int),
                ("emission_input", _c_int), ("shader", _c_void_p),
                ("normal_input", _c_int), ("alpha_input", _c_int),
                ("multiscatter", _c_int), ("coat_layering", _c_int),
                ("reflection_tint_rgb", _c_double * 3), ("bump_shadowing", _c_int),
                ("tangent_input", _c_int), ("anisotropy_aspect", _c_double),
                ("anisotropic_rotation", _c_double), ("node_normal_input", _c_int),
                ("emission_two_sided", _c_int)]


class _MaterialSample(_Struct):
    """Mirror of sunlit_material_sample."""
    _c_name = "sunlit_material_sample"
    _fields_ = [("size", ctypes.c_size_t), ("wi", _c_double * 3),
                ("weight", _c_double * 3), ("pdf_w", _c_double),
                ("flags", ctypes.c_uint)]


_DECLARATIONS.update({
    "sunlit_material_params_init": (None, [_struct_p("sunlit_material_params")]),
    "sunlit_material_sample_init": (None, [_struct_p("sunlit_material_sample")]),
    "sunlit_metal_ior": (_c_int, [_c_int, _c_double * 3, _c_double * 3]),
    "sunlit_material_create": (_c_int, [_struct_p("sunlit_material_params"),
                                        ctypes.POINTER(_c_void_p)]),
    "sunlit_material_destroy": (None, [_c_void_p]),
    "sunlit_material_evaluate": (_c_int, [_c_void_p, _c_double * 3,
                                          _c_double * 3, _c_double * 3]),
    "sunlit_material_pdf": (_c_int, [_c_void_p, _c_double * 3, _c_double * 3,
                                     _c_double_p]),
    "sunlit_material_sample_direction": (_c_int, [_c_void_p, _c_double * 3, _c_double,
                                                  _c_double, _c_double,
                                                  _struct_p("sunlit_material_sample")]),
    "sunlit_material_emission": (_c_int, [_c_void_p, _c_double * 3,
                                          _c_double * 3]),
    "sunlit_brdf_bake_default_nodes": (_c_int, [_c_int, ctypes.POINTER(_c_int),
                                                ctypes.POINTER(_c_int),
                                                ctypes.POINTER(_c_int)]),
})


def metal_ior(name):
    """(n, k) of a conductor preset (METALS), RGB each."""
    if name not in METALS:
        raise ValueError("unknown metal %r (expected one of %s)"
                         % (name, ", ".join(METALS)))
    n, k = (_c_double * 3)(), (_c_double * 3)()
    _check(library().sunlit_metal_ior(METALS[name], n, k))
    return np.array(n[:]), np.array(k[:])


def brdf_bake_default_nodes(model):
    """(n_sigma, n_theta, n_phi) that Brdf.bake(model, 0) uses."""
    if model not in BRDF_MODELS:
        raise ValueError("unknown BRDF model %r" % model)
    n = [_c_int(), _c_int(), _c_int()]
    _check(library().sunlit_brdf_bake_default_nodes(
        BRDF_MODELS[model], *[ctypes.byref(x) for x in n]))
    return tuple(x.value for x in n)


class Material(_Handle):
    """A sunlit_material: Material("conductor", roughness=0.1, metal="chromium"),
    Material("coat", base=other, roughness=0.05), Material("mix", base=a,
    second=b, mix_weight=0.3), Material("table", table=brdf). Children are
    copied by the library; a table must outlive the material (it is kept
    referenced here). Directions: local frame, normal +z; wo towards the
    camera, wi towards the light.

    Inputs that vary over the surface: `shader=` a Shader on the root, and
    any node's color_input, tint_input, roughness_input, mix_weight_input,
    tangent_input (anisotropy_aspect != 1) and node_normal_input (and the
    root's emission_input, normal_input, alpha_input) the register of that
    program the field reads at each hit (-1, the default: the constant
    field)."""

    _destroy = "sunlit_material_destroy"

    def __init__(self, kind="lambert", metal=None, **fields):
        if kind not in MATERIAL_TYPES:
            raise ValueError("unknown material type %r (expected one of %s)"
                             % (kind, ", ".join(MATERIAL_TYPES)))
        params = _MaterialParams()
        library().sunlit_material_params_init(ctypes.byref(params))
        params.type = MATERIAL_TYPES[kind]
        if metal is not None:
            n, k = metal_ior(metal)
            params.ior_n, params.ior_k = _vec3(n), _vec3(k)
        self._table = self._shader = None
        for name, value in fields.items():
            if name in ("base", "second", "table", "shader"):
                setattr(params, name, value.handle if value is not None else None)
                if name == "table":
                    self._table = value
                elif name == "shader":
                    self._shader = value  # the library retains it too
                continue
            if not hasattr(params, name) or name in ("size", "type"):
                raise ValueError("unknown material parameter %r" % name)
            current = getattr(params, name)
            if isinstance(current, ctypes.Array):
                setattr(params, name, _vec3(value))
            elif isinstance(current, int):
                setattr(params, name, int(value))
            else:
                setattr(params, name, float(value))
        handle = _c_void_p()
        _check(library().sunlit_material_create(ctypes.byref(params),
                                                ctypes.byref(handle)))
        super().__init__(handle.value)

    def evaluate(self, wo, wi):
        """f_s(wi -> wo) |cos theta_i| (RGB), delta lobes excluded."""
        out = (_c_double * 3)()
        _check(library().sunlit_material_evaluate(self._handle, _vec3(wo),
                                                  _vec3(wi), out))
        return np.array(out[:])

    def pdf(self, wo, wi):
        out = _c_double()
        _check(library().sunlit_material_pdf(self._handle, _vec3(wo), _vec3(wi),
                                             ctypes.byref(out)))
        return out.value

    def sample(self, wo, u1, u2, u3):
        """A dict: wi, weight (f |cos| / pdf), pdf_w, flags."""
        out = _MaterialSample()
        library().sunlit_material_sample_init(ctypes.byref(out))
        _check(library().sunlit_material_sample_direction(
            self._handle, _vec3(wo), float(u1), float(u2), float(u3),
            ctypes.byref(out)))
        return {"wi": np.array(out.wi[:]), "weight": np.array(out.weight[:]),
                "pdf_w": out.pdf_w, "flags": out.flags}

    def emission(self, wo):
        out = (_c_double * 3)()
        _check(library().sunlit_material_emission(self._handle, _vec3(wo), out))
        return np.array(out[:])


# ---- scenes and renders (modules scene and render) -----------------------------
# Mirrors of the scene, camera and render structs (sunlit.h "scenes" and
# "camera and render"; docs/rendering.md). Enums are C ints.

_RENDER_MAX_DEPTHS = 33  # SUNLIT_RENDER_MAX_DEPTHS
MAX_LIGHT_GROUPS = 32  # SUNLIT_MAX_LIGHT_GROUPS


class _MeshParams(_Struct):
    _c_name = "sunlit_mesh_params"
    _fields_ = [("size", _c_size_t), ("vertex_count", _c_int64),
                ("positions", _c_void_p), ("triangle_count", _c_int64),
                ("indices", _c_void_p), ("normal_mode", _c_int),
                ("normals", _c_void_p), ("uv_mode", _c_int),
                ("uvs", _c_void_p), ("material_indices", _c_void_p),
                ("material", ctypes.c_uint32), ("attribute_count", _c_int),
                ("attributes", _c_void_p),
                ("texspace_location", ctypes.c_float * 3),
                ("texspace_size", ctypes.c_float * 3)]


class _LampParams(_Struct):
    _c_name = "sunlit_lamp_params"
    _fields_ = [("size", _c_size_t), ("type", _c_int),
                ("lamp_to_world", _c_double * 16),
                ("color_rgb", _c_double * 3), ("power", _c_double),
                ("radius", _c_double), ("spot_size_deg", _c_double),
                ("spot_blend", _c_double), ("size_x", _c_double),
                ("size_y", _c_double), ("angle_deg", _c_double),
                ("visible_to_camera", _c_int)]


class _SceneInfo(_Struct):
    _c_name = "sunlit_scene_info"
    _fields_ = [("size", _c_size_t), ("mesh_count", _c_int),
                ("instance_count", _c_int), ("material_count", _c_int),
                ("lamp_count", _c_int), ("triangle_count", _c_int64),
                ("instanced_triangle_count", _c_int64),
                ("emissive_triangle_count", _c_int64),
                ("mesh_bytes", _c_size_t),
                ("corner_attribute_bytes", _c_size_t),
                ("instance_bytes", _c_size_t), ("light_bytes", _c_size_t),
                ("embree_bytes", _c_size_t),
                ("bounds_min", _c_double * 3), ("bounds_max", _c_double * 3),
                ("committed", _c_int)]


class _CameraParams(_Struct):
    _c_name = "sunlit_camera_params"
    _fields_ = [("size", _c_size_t), ("type", _c_int),
                ("camera_to_world", _c_double * 16),
                ("focal_length_mm", _c_double), ("sensor_width_mm", _c_double),
                ("sensor_height_mm", _c_double), ("sensor_fit", _c_int),
                ("shift_x", _c_double), ("shift_y", _c_double),
                ("ortho_scale", _c_double), ("clip_start", _c_double),
                ("clip_end", _c_double), ("aperture_fstop", _c_double),
                ("focus_distance", _c_double)]


class _RenderParams(_Struct):
    _c_name = "sunlit_render_params"
    _fields_ = [("size", _c_size_t), ("width", _c_int), ("height", _c_int),
                ("border_x", _c_int), ("border_y", _c_int),
                ("border_width", _c_int), ("border_height", _c_int),
                ("samples", _c_int), ("noise_threshold", _c_double),
                ("noise_reference", _c_double), ("min_samples", _c_int),
                ("time_limit_s", _c_double), ("max_bounces", _c_int),
                ("rr_start_bounce", _c_int), ("tile_size", _c_int),
                ("seed", ctypes.c_uint64), ("filter_width_px", _c_double),
                ("samples_per_pass", _c_int), ("sampler", _c_int),
                ("film_transparent", _c_int), ("shadow_catcher_pass", _c_int),
                ("data_passes", _c_int), ("light_groups", _c_int),
                ("light_passes", _c_int), ("cryptomatte_ranks", _c_int),
                ("transparent_glass", _c_int), ("transparent_glass_roughness", _c_double),
                ("mist", _c_int), ("mist_start", _c_double), ("mist_depth", _c_double),
                ("mist_exponent", _c_double), ("uv_pass", _c_int), ("ao_pass", _c_int),
                ("ao_distance", _c_double), ("normal_pass", _c_int),
                ("clamp_direct", _c_double), ("clamp_indirect", _c_double),
                ("filter_glossy", _c_double), ("caustics_reflective", _c_int),
                ("caustics_refractive", _c_int), ("light_tree", _c_int)]


# sunlit_sampler's pinned values (sunlit.h).
SAMPLERS = {"independent": 0, "sobol": 1}


class _RenderProgress(_Struct):
    _c_name = "sunlit_render_progress"
    _fields_ = [("size", _c_size_t), ("state", _c_int),
                ("passes_done", _c_int), ("samples_done", _c_int),
                ("fraction_done", _c_double), ("elapsed_s", _c_double),
                ("relative_error_mean", _c_double),
                ("relative_error_p95", _c_double),
                ("pixels_converged", _c_int64), ("pixels", _c_int64)]


class _RenderStats(_Struct):
    _c_name = "sunlit_render_stats"
    _fields_ = [("size", _c_size_t),
                ("energy_by_depth", _c_double * _RENDER_MAX_DEPTHS),
                ("energy_background", _c_double),
                ("energy_environment", _c_double),
                ("energy_parallel", _c_double), ("energy_lamps", _c_double),
                ("energy_emission", _c_double), ("energy_total", _c_double),
                ("recommended_max_bounces", _c_int),
                ("camera_rays", _c_int64), ("intersection_rays", _c_int64),
                ("occlusion_rays", _c_int64), ("elapsed_s", _c_double),
                ("rays_per_second", _c_double), ("film_bytes", _c_size_t),
                ("dropped_contributions", _c_int64)]


_DECLARATIONS.update({
    "sunlit_scene_create": (_c_int, [_c_void_p, ctypes.POINTER(_c_void_p)]),
    "sunlit_scene_destroy": (None, [_c_void_p]),
    "sunlit_mesh_params_init": (None, [_struct_p("sunlit_mesh_params")]),
    "sunlit_scene_add_mesh": (_c_int, [_c_void_p, _struct_p("sunlit_mesh_params"),
                                       ctypes.POINTER(_c_int)]),
    "sunlit_scene_replace_mesh": (_c_int, [_c_void_p, _c_int, _struct_p("sunlit_mesh_params")]),
    "sunlit_scene_remove_mesh": (_c_int, [_c_void_p, _c_int]),
    "sunlit_scene_add_instance": (_c_int, [_c_void_p, _c_int, _c_double * 16,
                                           ctypes.POINTER(_c_int)]),
    "sunlit_scene_set_instance_transform": (_c_int, [_c_void_p, _c_int,
                                                     _c_double * 16]),
    "sunlit_scene_remove_instance": (_c_int, [_c_void_p, _c_int]),
    "sunlit_scene_set_instance_shadow_terminator": (_c_int, [_c_void_p, _c_int, _c_double,
                                                             _c_double]),
    "sunlit_scene_set_instance_holdout": (_c_int, [_c_void_p, _c_int, _c_int]),
    "sunlit_scene_set_instance_camera_visible": (_c_int, [_c_void_p, _c_int, _c_int]),
    "sunlit_scene_set_instance_shadow_catcher": (_c_int, [_c_void_p, _c_int, _c_int]),
    "sunlit_scene_set_instance_shadow_visible": (_c_int, [_c_void_p, _c_int, _c_int]),
    "sunlit_scene_set_instance_bounce_visible": (_c_int, [_c_void_p, _c_int, _c_int, _c_int]),
    "sunlit_scene_set_lamp_bounce_visible": (_c_int, [_c_void_p, _c_int, _c_int, _c_int]),
    "sunlit_scene_set_lamp_light_group": (_c_int, [_c_void_p, _c_int, _c_int]),
    "sunlit_scene_set_instance_light_group": (_c_int, [_c_void_p, _c_int, _c_int]),
    "sunlit_scene_set_environment_light_groups": (_c_int, [_c_void_p, _c_int, _c_int]),
    "sunlit_scene_add_material": (_c_int, [_c_void_p, _c_void_p,
                                           ctypes.POINTER(_c_int)]),
    "sunlit_scene_set_material": (_c_int, [_c_void_p, _c_int, _c_void_p]),
    "sunlit_scene_set_environment": (_c_int, [_c_void_p, _c_void_p]),
    "sunlit_lamp_params_init": (None, [_struct_p("sunlit_lamp_params")]),
    "sunlit_scene_add_lamp": (_c_int, [_c_void_p, _struct_p("sunlit_lamp_params"),
                                       ctypes.POINTER(_c_int)]),
    "sunlit_scene_set_lamp": (_c_int, [_c_void_p, _c_int, _struct_p("sunlit_lamp_params")]),
    "sunlit_scene_remove_lamp": (_c_int, [_c_void_p, _c_int]),
    "sunlit_scene_commit": (_c_int, [_c_void_p]),
    "sunlit_scene_info_init": (None, [_struct_p("sunlit_scene_info")]),
    "sunlit_scene_get_info": (_c_int, [_c_void_p, _struct_p("sunlit_scene_info")]),
    "sunlit_camera_params_init": (None, [_struct_p("sunlit_camera_params")]),
    "sunlit_render_params_init": (None, [_struct_p("sunlit_render_params")]),
    "sunlit_render_create": (_c_int, [_c_void_p, _struct_p("sunlit_camera_params"),
                                      _struct_p("sunlit_render_params"),
                                      ctypes.POINTER(_c_void_p)]),
    "sunlit_render_destroy": (None, [_c_void_p]),
    "sunlit_render_start": (_c_int, [_c_void_p]),
    "sunlit_render_cancel": (_c_int, [_c_void_p]),
    "sunlit_render_wait": (_c_int, [_c_void_p]),
    "sunlit_render_run": (_c_int, [_c_void_p]),
    "sunlit_render_progress_init": (None, [_struct_p("sunlit_render_progress")]),
    "sunlit_render_get_progress": (_c_int, [_c_void_p, _struct_p("sunlit_render_progress")]),
    "sunlit_render_read_pass": (_c_int, [_c_void_p, _c_int, _c_void_p, _c_int,
                                         _c_size_t, _c_int]),
    "sunlit_render_read_light_group": (_c_int, [_c_void_p, _c_int, _c_void_p, _c_int,
                                                _c_size_t, _c_int]),
    "sunlit_render_write_exr": (_c_int, [_c_void_p, _c_int, _c_char_p]),
    "sunlit_render_read_cryptomatte": (_c_int, [_c_void_p, _c_int, _c_void_p, _c_void_p,
                                                _c_int]),
    "sunlit_render_stats_init": (None, [_struct_p("sunlit_render_stats")]),
    "sunlit_render_get_stats": (_c_int, [_c_void_p, _struct_p("sunlit_render_stats")]),
    "sunlit_ldr_draw_text": (_c_int, [_c_void_p, _c_int, _c_int, _c_int, _c_int,
                                      _c_int, _c_void_p, _c_char_p,
                                      ctypes.POINTER(_c_int)]),
})

ATTRIBUTE_MODES = {"none": 0, "vertex": 1, "corner": 2}
LAMP_TYPES = {"point": 0, "spot": 1, "area-rectangle": 2, "area-disk": 3,
              "sun": 4}
CAMERA_TYPES = {"perspective": 0, "orthographic": 1}
# sunlit_id_kind's pinned values (Cryptomatte coverage).
ID_KINDS = {"instance": 0, "material": 1}
# sunlit_bounce_ray's pinned values.
BOUNCE_RAYS = {"diffuse": 0, "glossy": 1, "transmission": 2}
SENSOR_FITS = {"auto": 0, "horizontal": 1, "vertical": 2}
RENDER_STATES = {0: "created", 1: "running", 2: "finished", 3: "cancelled",
                 4: "failed"}
# Passes: the library's number and the channels it holds.
PASSES = {"combined": (0, 4), "albedo": (1, 3), "normal": (2, 3),
          "variance": (3, 3), "sample_count": (4, 1), "shadow_catcher": (5, 3),
          "shadow_catcher_matte": (6, 4), "depth": (7, 1), "instance_id": (8, 1),
          "material_index": (9, 1),
          # The light passes (render params light_passes), sunlit_pass 10..20.
          "diffuse_direct": (10, 3), "diffuse_indirect": (11, 3), "diffuse_color": (12, 3),
          "glossy_direct": (13, 3), "glossy_indirect": (14, 3), "glossy_color": (15, 3),
          "transmission_direct": (16, 3), "transmission_indirect": (17, 3),
          "transmission_color": (18, 3), "emission": (19, 3), "environment": (20, 3),
          "mist": (21, 1), "uv": (22, 3), "ao": (23, 3), "surface_normal": (24, 3)}
_PASS_NUMBERS = {name: number for name, (number, _) in PASSES.items()}


def _matrix16(matrix, what):
    """A row-major 4 x 4 matrix (any nested sequence or array) as 16
    doubles; ValueError naming `what` for another shape."""
    m = np.asarray(matrix, dtype=np.float64)
    if m.shape != (4, 4):
        raise ValueError("%s must be a 4 x 4 matrix, got shape %s"
                         % (what, m.shape))
    return (_c_double * 16)(*m.reshape(16))


def _mesh_array(array, name, dtype, columns, rows=None):
    """One mesh array as the library reads it: `dtype` (float32 or uint32)
    in C order with `columns` values a row. Passed as it is when it already
    is that (no copy in the binding: the library copies it once); converted
    once (np.ascontiguousarray) otherwise. A flat array of rows x columns
    values is taken as rows x columns. `rows` (when given) is the count the
    array must have. ValueError naming the array for a wrong shape, a
    non-numeric dtype, integers asked for and floats given, or indices out
    of uint32."""
    a = np.asarray(array)
    kind = a.dtype.kind
    if dtype == np.uint32:
        if kind not in "iu":
            raise ValueError("%s must hold integers (uint32), got %s"
                             % (name, a.dtype))
        if a.size and a.dtype != np.uint32 and (a.min() < 0 or a.max() > 0xFFFFFFFF):
            raise ValueError("%s holds values outside 0 .. 2^32 - 1" % name)
    elif kind not in "fiu":
        raise ValueError("%s must hold real numbers (float32), got %s"
                         % (name, a.dtype))
    if a.ndim == 1 and columns > 1 and a.size % columns == 0:
        a = a.reshape(-1, columns)
    shape_ok = (a.ndim == 2 and a.shape[1] == columns) or (columns == 1 and a.ndim == 1)
    if not shape_ok:
        raise ValueError("%s must be N x %d, got shape %s" % (name, columns, a.shape))
    if rows is not None and a.shape[0] != rows:
        raise ValueError("%s has %d rows, expected %d" % (name, a.shape[0], rows))
    if a.dtype != dtype or not a.flags.c_contiguous:
        a = np.ascontiguousarray(a, dtype=dtype)
    return a


def _attribute(array, name, per_vertex_rows, per_corner_rows, columns, mode):
    """(mode code, array) of an optional per-vertex or per-corner
    attribute: shape vertex_count x columns per vertex, triangle_count x
    3 x columns (or 3 triangle_count x columns) per corner; mode "auto"
    picks by shape, per vertex when both fit."""
    if array is None:
        return ATTRIBUTE_MODES["none"], None
    a = np.asarray(array)
    if mode == "auto":
        rows = (a.shape[0] if a.ndim == 2 and a.shape[1] == columns else
                a.size // columns if a.ndim == 1 and a.size % columns == 0 else
                3 * a.shape[0] if a.ndim == 3 and a.shape[1:] == (3, columns) else
                None)
        if rows == per_vertex_rows and a.ndim != 3:
            mode = "vertex"
        elif rows == per_corner_rows:
            mode = "corner"
        else:
            raise ValueError(
                "%s has shape %s: expected %d x %d (per vertex) or %d x 3 x %d "
                "(per corner)" % (name, a.shape, per_vertex_rows, columns,
                                  per_corner_rows // 3, columns))
    if mode not in ("vertex", "corner"):
        raise ValueError("%s mode must be auto, vertex or corner, got %r"
                         % (name, mode))
    rows = per_vertex_rows if mode == "vertex" else per_corner_rows
    if a.ndim == 3:
        a = a.reshape(-1, columns)
    return ATTRIBUTE_MODES[mode], _mesh_array(a, name, np.float32, columns, rows)


def _mesh_attributes(attributes, vertex_count, triangle_count, keep):
    """The sunlit_mesh_attribute array of add_mesh's `attributes`: (name,
    kind, array) or (name, kind, array, mode) each, kind "generic" or
    "tangent" (MESH_ATTRIBUTE_KINDS), the array vertex_count x C (per
    vertex) or triangle_count x 3 x C (per corner; also 3 triangle_count x
    C), C in 1..4 (a tangent: 4, xyz and the bitangent sign), mode "auto"
    (by shape), "vertex" or "corner". The arrays and names go into `keep`."""
    attributes = list(attributes)
    array = _struct_array(_MeshAttribute, len(attributes))
    for slot, attribute in zip(array, attributes):
        if len(attribute) == 3:
            (name, kind, data), mode = attribute, "auto"
        elif len(attribute) == 4:
            name, kind, data, mode = attribute
        else:
            raise ValueError("a mesh attribute is (name, kind, array[, mode]), got %d "
                             "items" % len(attribute))
        data = np.asarray(data)
        components = data.shape[-1] if data.ndim >= 2 else 1
        if data.ndim == 1:
            data = data[:, np.newaxis]
        what = "attribute %r" % (name,)
        if not 1 <= components <= 4:
            raise ValueError("%s has %d components, expected 1..4" % (what, components))
        code, values = _attribute(data, what, vertex_count, 3 * triangle_count,
                                  components, mode)
        encoded = name.encode("utf-8") if isinstance(name, str) else bytes(name)
        keep.extend((values, encoded))
        slot.name = encoded
        slot.kind = _enum_value(MESH_ATTRIBUTE_KINDS, kind, "mesh attribute kind")
        slot.components, slot.mode = components, code
        slot.data = values.ctypes.data
    keep.append(array)
    return array, len(attributes)


def _mesh_params(positions, indices, normals=None, uvs=None,
                 material_indices=None, material=0, normal_mode="auto",
                 uv_mode="auto", attributes=None, texspace=None):
    """A _MeshParams pointing into the arrays it was built from, and those
    arrays (keep them alive for the call)."""
    p = _mesh_array(positions, "positions", np.float32, 3)
    t = _mesh_array(indices, "indices", np.uint32, 3)
    if t.size and int(t.max()) >= p.shape[0]:
        raise ValueError("indices refer to vertex %d; there are %d"
                         % (int(t.max()), p.shape[0]))
    keep = [p, t]
    params = _MeshParams()
    library().sunlit_mesh_params_init(ctypes.byref(params))
    params.vertex_count, params.positions = p.shape[0], p.ctypes.data
    params.triangle_count, params.indices = t.shape[0], t.ctypes.data
    mode, n = _attribute(normals, "normals", p.shape[0], 3 * t.shape[0], 3,
                         normal_mode)
    params.normal_mode = mode
    if n is not None:
        params.normals = n.ctypes.data
        keep.append(n)
    mode, uv = _attribute(uvs, "uvs", p.shape[0], 3 * t.shape[0], 2, uv_mode)
    params.uv_mode = mode
    if uv is not None:
        params.uvs = uv.ctypes.data
        keep.append(uv)
    if material_indices is not None:
        m = _mesh_array(material_indices, "material_indices", np.uint32, 1,
                        t.shape[0])
        params.material_indices = m.ctypes.data
        keep.append(m)
    params.material = int(material)
    if attributes:
        array, count = _mesh_attributes(attributes, p.shape[0], t.shape[0], keep)
        params.attributes, params.attribute_count = ctypes.addressof(array), count
    if texspace is not None:
        location, size = texspace
        params.texspace_location = (ctypes.c_float * 3)(*_vec3(location))
        params.texspace_size = (ctypes.c_float * 3)(*_vec3(size))
    return params, keep


def look_at(eye, target, up=(0.0, 0.0, 1.0)):
    """The 4 x 4 camera_to_world (Blender's convention: the camera looks
    down its -Z with +Y up) of a camera at `eye` aimed at `target`."""
    eye = np.asarray(eye, dtype=np.float64)
    forward = np.asarray(target, dtype=np.float64) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, np.asarray(up, dtype=np.float64))
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, true_up, -forward, eye
    return m


def camera_params(kind="perspective", matrix=None, sensor_fit="auto",
                  **fields):
    """A sunlit_camera_params with the library's defaults, `kind`
    ("perspective" or "orthographic"), camera_to_world `matrix` (4 x 4,
    e.g. look_at(...)) and any other field by keyword (focal_length_mm,
    sensor_width_mm, shift_x, ortho_scale, clip_start, aperture_fstop,
    ...)."""
    params = _CameraParams()
    library().sunlit_camera_params_init(ctypes.byref(params))
    if kind not in CAMERA_TYPES:
        raise ValueError("unknown camera type %r (expected one of %s)"
                         % (kind, ", ".join(CAMERA_TYPES)))
    params.type = CAMERA_TYPES[kind]
    if sensor_fit not in SENSOR_FITS:
        raise ValueError("unknown sensor fit %r" % sensor_fit)
    params.sensor_fit = SENSOR_FITS[sensor_fit]
    if matrix is not None:
        params.camera_to_world = _matrix16(matrix, "camera matrix")
    for name, value in fields.items():
        if name in ("size", "type", "sensor_fit", "camera_to_world") or \
                not hasattr(params, name):
            raise TypeError("unknown camera parameter %r" % name)
        setattr(params, name, float(value))
    return params


def _integer_field(params, name, value, what):
    """`value` for the integer field `name` of the ctypes struct `params`:
    a whole number (Python or numpy integer; bool is refused, being a flag,
    and so are floats, which int() would truncate) within the range of the
    field's C type, which ctypes would otherwise wrap silently (a seed of -1
    becoming 2^64 - 1). TypeError or ValueError naming the parameter."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError("%s parameter %r must be an integer, got %r"
                        % (what, name, value))
    c_type = dict(params._fields_)[name]
    bits = 8 * ctypes.sizeof(c_type)
    signed = c_type(-1).value < 0
    lo, hi = (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if signed else (0, (1 << bits) - 1)
    value = int(value)
    if not lo <= value <= hi:
        raise ValueError("%s parameter %r = %d is outside %d..%d"
                         % (what, name, value, lo, hi))
    return value


def render_params(**fields):
    """A sunlit_render_params with the library's defaults and any field by
    keyword (width, height, samples, noise_threshold, time_limit_s,
    max_bounces, seed, border_x, ..., samples_per_pass, sampler,
    film_transparent, shadow_catcher_pass, data_passes, light_groups,
    light_passes, cryptomatte_ranks, transparent_glass,
    transparent_glass_roughness, mist, mist_start, mist_depth, mist_exponent,
    uv_pass, ao_pass, ao_distance, normal_pass, clamp_direct, clamp_indirect,
    filter_glossy, caustics_reflective, caustics_refractive, light_tree). Integer
    fields take integers only, within their C type's range (_integer_field);
    the library checks the rest of their ranges. sampler is "independent"
    or "sobol" (SAMPLERS; the integer values are accepted too)."""
    params = _RenderParams()
    library().sunlit_render_params_init(ctypes.byref(params))
    for name, value in fields.items():
        if name == "size" or not hasattr(params, name):
            raise TypeError("unknown render parameter %r" % name)
        if name == "sampler" and isinstance(value, str):
            if value not in SAMPLERS:
                raise ValueError("unknown sampler %r (expected one of %s)"
                                 % (value, ", ".join(SAMPLERS)))
            value = SAMPLERS[value]
        current = getattr(params, name)
        setattr(params, name, _integer_field(params, name, value, "render")
                if isinstance(current, int) else float(value))
    return params


def _lamp_params(kind="point", matrix=None, **fields):
    params = _LampParams()
    library().sunlit_lamp_params_init(ctypes.byref(params))
    if kind not in LAMP_TYPES:
        raise ValueError("unknown lamp type %r (expected one of %s)"
                         % (kind, ", ".join(LAMP_TYPES)))
    params.type = LAMP_TYPES[kind]
    if matrix is not None:
        params.lamp_to_world = _matrix16(matrix, "lamp matrix")
    for name, value in fields.items():
        if name in ("size", "type", "lamp_to_world") or not hasattr(params, name):
            raise TypeError("unknown lamp parameter %r" % name)
        current = getattr(params, name)
        if isinstance(current, ctypes.Array):
            setattr(params, name, _vec3(value))
        elif isinstance(current, int):
            setattr(params, name, int(value))
        else:
            setattr(params, name, float(value))
    return params


class Scene(_Handle):
    """A sunlit_scene on a Device (None: the library's default device):
    meshes from numpy arrays (copied by the library, so the arrays may be
    changed or freed afterwards), instances of them by 4 x 4 transforms,
    materials, lamps and the environment. Changes take effect at commit().
    The scene keeps its device alive; a Render keeps its scene alive."""

    _destroy = "sunlit_scene_destroy"

    def __init__(self, device=None):
        handle = _c_void_p()
        _check(library().sunlit_scene_create(
            device.handle if device is not None else None, ctypes.byref(handle)))
        super().__init__(handle.value)
        self._device = device
        self._outlives(device)

    def add_mesh(self, positions, indices, normals=None, uvs=None,
                 material_indices=None, material=0, normal_mode="auto",
                 uv_mode="auto", attributes=None, texspace=None):
        """Add a triangle mesh and return its id. positions: N x 3 (or 3N)
        float32 in the object frame; indices: M x 3 uint32, counter-clockwise
        front; normals: N x 3 per vertex or M x 3 x 3 per corner (need not be
        unit); uvs: N x 2 or M x 3 x 2 (the default UV map); material_indices:
        M uint32 into the scene's materials, else every triangle uses
        `material`. attributes: named attributes the shading programs read,
        [(name, kind, array[, mode])] (_mesh_attributes: UV maps, their
        tangents, colour attributes); texspace: (location, size) of the
        generated coordinates (None or a zero size: the bounding box).
        Arrays that are already float32 / uint32 and C-contiguous are read
        where they are; others are converted once."""
        params, keep = _mesh_params(positions, indices, normals, uvs,
                                    material_indices, material, normal_mode,
                                    uv_mode, attributes, texspace)
        mesh_id = _c_int()
        _check(library().sunlit_scene_add_mesh(self._handle, ctypes.byref(params),
                                               ctypes.byref(mesh_id)))
        del keep
        return mesh_id.value

    def replace_mesh(self, mesh_id, positions, indices, normals=None, uvs=None,
                     material_indices=None, material=0, normal_mode="auto",
                     uv_mode="auto", attributes=None, texspace=None):
        """New geometry for mesh `mesh_id` (its instances keep their
        transforms), as add_mesh takes it."""
        params, keep = _mesh_params(positions, indices, normals, uvs,
                                    material_indices, material, normal_mode,
                                    uv_mode, attributes, texspace)
        _check(library().sunlit_scene_replace_mesh(self._handle, int(mesh_id),
                                                   ctypes.byref(params)))
        del keep

    def remove_mesh(self, mesh_id):
        _check(library().sunlit_scene_remove_mesh(self._handle, int(mesh_id)))

    def add_instance(self, mesh_id, matrix=None):
        """Place mesh `mesh_id` by a 4 x 4 object_to_world (identity when
        None); returns the instance's id."""
        m = _matrix16(np.eye(4) if matrix is None else matrix, "instance matrix")
        instance_id = _c_int()
        _check(library().sunlit_scene_add_instance(self._handle, int(mesh_id), m,
                                                   ctypes.byref(instance_id)))
        return instance_id.value

    def set_instance_transform(self, instance_id, matrix):
        _check(library().sunlit_scene_set_instance_transform(
            self._handle, int(instance_id), _matrix16(matrix, "instance matrix")))

    def remove_instance(self, instance_id):
        _check(library().sunlit_scene_remove_instance(self._handle, int(instance_id)))

    def set_instance_shadow_terminator(self, instance_id, geometry_offset, shading_offset):
        """Cycles' Shadow Terminator settings of an instance (Blender's
        Geometry Offset and Shading Offset, 0 .. 1 in its UI); a new instance
        has 0 and 0. Taken at the next commit."""
        _check(library().sunlit_scene_set_instance_shadow_terminator(
            self._handle, int(instance_id), float(geometry_offset), float(shading_offset)))

    def set_instance_holdout(self, instance_id, holdout):
        """Hold an instance out of the image (Blender's Holdout): camera rays
        that reach it bring back nothing and no coverage; other rays see
        it. A new instance is not held out. Taken at the next commit."""
        _check(library().sunlit_scene_set_instance_holdout(
            self._handle, int(instance_id), 1 if holdout else 0))

    def set_instance_camera_visible(self, instance_id, visible):
        """Whether camera rays see an instance (Blender's Ray Visibility >
        Camera); when not, they pass through it, and every other ray still
        sees it. A new instance is seen. Taken at the next commit."""
        _check(library().sunlit_scene_set_instance_camera_visible(
            self._handle, int(instance_id), 1 if visible else 0))

    def set_instance_bounce_visible(self, instance_id, ray, visible):
        """Whether bounce rays of kind `ray` ("diffuse", "glossy",
        "transmission": BOUNCE_RAYS) see an instance (Blender's Ray
        Visibility > Diffuse, Glossy, Transmission); a new instance is seen
        by all. Taken at the next commit."""
        if ray not in BOUNCE_RAYS:
            raise ValueError("unknown bounce ray %r (expected one of %s)"
                             % (ray, ", ".join(BOUNCE_RAYS)))
        _check(library().sunlit_scene_set_instance_bounce_visible(
            self._handle, int(instance_id), BOUNCE_RAYS[ray], 1 if visible else 0))

    def set_instance_shadow_visible(self, instance_id, visible):
        """Whether an instance casts shadows (Blender's Ray Visibility >
        Shadow); a new instance does. Taken at the next commit."""
        _check(library().sunlit_scene_set_instance_shadow_visible(
            self._handle, int(instance_id), 1 if visible else 0))

    def set_instance_shadow_catcher(self, instance_id, shadow_catcher):
        """Make an instance a shadow catcher (Blender's Visibility > Shadow
        Catcher): camera samples that reach it first record the light the
        rest of the scene takes from it or gives it (the "shadow_catcher"
        pass) instead of its own colour. A new instance is not one. Taken
        at the next commit."""
        _check(library().sunlit_scene_set_instance_shadow_catcher(
            self._handle, int(instance_id), 1 if shadow_catcher else 0))

    def set_lamp_light_group(self, lamp_id, group):
        """A lamp's light group (0 .. MAX_LIGHT_GROUPS - 1; -1: none)."""
        _check(library().sunlit_scene_set_lamp_light_group(self._handle, int(lamp_id),
                                                           int(group)))

    def set_instance_light_group(self, instance_id, group):
        """The light group of an instance's emission (-1: none)."""
        _check(library().sunlit_scene_set_instance_light_group(self._handle, int(instance_id),
                                                               int(group)))

    def set_environment_light_groups(self, map_group, sun_group):
        """The light groups of the environment's map and of its extracted
        sun (-1: none)."""
        _check(library().sunlit_scene_set_environment_light_groups(
            self._handle, int(map_group), int(sun_group)))

    def add_material(self, material):
        """Append a Material (retained by the scene) and return its index."""
        index = _c_int()
        _check(library().sunlit_scene_add_material(self._handle, material.handle,
                                                   ctypes.byref(index)))
        return index.value

    def set_material(self, index, material):
        _check(library().sunlit_scene_set_material(self._handle, int(index),
                                                   material.handle))

    def set_environment(self, environment):
        """The Environment lighting the scene (retained), or None (black)."""
        _check(library().sunlit_scene_set_environment(
            self._handle, environment.handle if environment is not None else None))

    def add_lamp(self, kind="point", matrix=None, **fields):
        """Add a lamp: kind in LAMP_TYPES, lamp_to_world `matrix` (4 x 4),
        and the fields of sunlit_lamp_params (color_rgb, power, radius,
        spot_size_deg, spot_blend, size_x, size_y, angle_deg,
        visible_to_camera). Returns its id."""
        params = _lamp_params(kind, matrix, **fields)
        lamp_id = _c_int()
        _check(library().sunlit_scene_add_lamp(self._handle, ctypes.byref(params),
                                               ctypes.byref(lamp_id)))
        return lamp_id.value

    def set_lamp(self, lamp_id, kind="point", matrix=None, **fields):
        params = _lamp_params(kind, matrix, **fields)
        _check(library().sunlit_scene_set_lamp(self._handle, int(lamp_id),
                                               ctypes.byref(params)))

    def set_lamp_bounce_visible(self, lamp_id, ray, visible):
        """Whether a lamp lights the lobes of kind `ray` ("diffuse",
        "glossy", "transmission": BOUNCE_RAYS; Blender's Ray Visibility on
        a light): when not, those lobes neither sample it nor see it. A new
        lamp lights all. Taken at the next commit."""
        if ray not in BOUNCE_RAYS:
            raise ValueError("unknown bounce ray %r (expected one of %s)"
                             % (ray, ", ".join(BOUNCE_RAYS)))
        _check(library().sunlit_scene_set_lamp_bounce_visible(
            self._handle, int(lamp_id), BOUNCE_RAYS[ray], 1 if visible else 0))

    def remove_lamp(self, lamp_id):
        _check(library().sunlit_scene_remove_lamp(self._handle, int(lamp_id)))

    def commit(self):
        """Build what changed (Embree BVHs, light distributions). Raises
        SunlitBusy while a render of the scene runs: the staged changes are
        kept, and a commit after the render is cancelled or has ended
        builds them."""
        _check(library().sunlit_scene_commit(self._handle))

    @property
    def info(self):
        """sunlit_scene_info as a dict (counts, bytes, bounds, committed)."""
        info = _SceneInfo()
        library().sunlit_scene_info_init(ctypes.byref(info))
        _check(library().sunlit_scene_get_info(self._handle, ctypes.byref(info)))
        result = _struct_dict(info)
        result["committed"] = bool(result["committed"])
        return result


class Render(_Handle):
    """A sunlit_render of a committed Scene through a camera
    (camera_params(...)) with render_params(...) fields by keyword:

        render = Render(scene, camera_params(matrix=look_at(eye, target)),
                        width=320, height=180, samples=16)
        render.run()                       # or start(); ...; wait()
        rgba = render.read_pass("combined")  # H x W x 4 float32

    Every call is a ctypes call, which releases the GIL: wait() blocks in
    the library without holding it, so another Python thread can poll
    progress or cancel() meanwhile."""

    _destroy = "sunlit_render_destroy"

    def __init__(self, scene, camera=None, **params):
        if camera is None:
            camera = camera_params()
        p = render_params(**params)
        handle = _c_void_p()
        _check(library().sunlit_render_create(scene.handle, ctypes.byref(camera),
                                              ctypes.byref(p), ctypes.byref(handle)))
        super().__init__(handle.value)
        self._scene = scene  # the scene must outlive the render
        self._outlives(scene)
        self.width = p.border_width if p.border_width else p.width
        self.height = p.border_height if p.border_height else p.height
        self.cryptomatte_ranks = p.cryptomatte_ranks

    def start(self):
        _check(library().sunlit_render_start(self._handle))

    def cancel(self):
        """Ask a running render to stop (any thread); returns at once."""
        _check(library().sunlit_render_cancel(self._handle))

    def wait(self):
        """Block until the render ends. Returns "finished" or "cancelled"
        (the film keeps the passes completed); raises SunlitError when the
        render failed."""
        status = library().sunlit_render_wait(self._handle)
        if status == 7:  # SUNLIT_ERROR_CANCELLED
            return "cancelled"
        _check(status)
        return "finished"

    def run(self):
        """start() + wait()."""
        self.start()
        return self.wait()

    @property
    def progress(self):
        """A dict: state ("created", "running", "finished", "cancelled",
        "failed"), passes_done, samples_done, fraction_done, elapsed_s,
        relative_error_mean, relative_error_p95, pixels_converged, pixels."""
        out = _RenderProgress()
        library().sunlit_render_progress_init(ctypes.byref(out))
        _check(library().sunlit_render_get_progress(self._handle, ctypes.byref(out)))
        result = _struct_dict(out)
        result["state"] = RENDER_STATES.get(out.state, "unknown")
        return result

    def read_pass(self, name="combined", channels=None, flip=False, out=None):
        """A pass of the rendered rectangle as an H x W x channels float32
        array (channels 1..4; default the pass's own: combined 4, albedo,
        normal and variance 3, sample_count 1), written by the library into
        `out` when given (a float32 array of that shape with contiguous
        pixels; padded and row-reversed views included). flip=True puts the
        bottom row first (Blender's order). Readable while the render runs:
        the last completed pass."""
        if name not in PASSES:
            raise ValueError("unknown pass %r (expected one of %s)"
                             % (name, ", ".join(PASSES)))
        number, own = PASSES[name]
        channels = own if channels is None else int(channels)
        if not 1 <= channels <= 4:
            raise ValueError("channels must be 1..4, got %d" % channels)
        shape = (self.height, self.width, channels)
        if out is None:
            out = np.empty(shape, dtype=np.float32)
        elif out.shape != shape and not (channels == 1 and out.shape == shape[:2]):
            raise ValueError("out has shape %s, expected %s" % (out.shape, shape))
        _, pointer, stride, flipped, _ = _buffer_view(out, True)
        _check(library().sunlit_render_read_pass(
            self._handle, number, pointer, channels, stride,
            int(bool(flip) != flipped)))
        return out

    def read_light_group(self, group, flip=False):
        """Light group `group`'s pass (params light_groups) as an H x W x 3
        float32 array; flip as read_pass."""
        out = np.empty((self.height, self.width, 3), dtype=np.float32)
        _, pointer, stride, flipped, _ = _buffer_view(out, True)
        _check(library().sunlit_render_read_light_group(
            self._handle, int(group), pointer, 3, stride, int(bool(flip) != flipped)))
        return out

    def read_cryptomatte(self, kind, flip=False):
        """Cryptomatte coverage of ids of `kind` ("instance" or "material":
        ID_KINDS; render params cryptomatte_ranks R) once the render has
        ended: (ids int32 H x W x R, coverage float32 H x W x R), ranked by
        coverage, the largest first; (-1, 0) past the ids a pixel met.
        flip: bottom row first, as read_pass."""
        if kind not in ID_KINDS:
            raise ValueError("unknown id kind %r (expected one of %s)"
                             % (kind, ", ".join(ID_KINDS)))
        ranks = max(1, self.cryptomatte_ranks)
        ids = np.empty((self.height, self.width, ranks), dtype=np.int32)
        coverage = np.empty((self.height, self.width, ranks), dtype=np.float32)
        _check(library().sunlit_render_read_cryptomatte(
            self._handle, ID_KINDS[kind], ids.ctypes.data, coverage.ctypes.data,
            int(bool(flip))))
        return ids, coverage

    def write_exr(self, path, name="combined"):
        if name not in PASSES:
            raise ValueError("unknown pass %r" % name)
        _check(library().sunlit_render_write_exr(self._handle, PASSES[name][0],
                                                 _path_bytes(path)))

    @property
    def stats(self):
        """sunlit_render_stats as a dict (energy_by_depth a list of 33,
        energy by source kind, recommended_max_bounces, rays, ...)."""
        out = _RenderStats()
        library().sunlit_render_stats_init(ctypes.byref(out))
        _check(library().sunlit_render_get_stats(self._handle, ctypes.byref(out)))
        return _struct_dict(out)


def draw_text(srgb, x, y, text, height_px=16, rgb=(255, 255, 255)):
    """Draw one line of text into an H x W x 3 uint8 sRGB array (C order,
    changed in place) with its baseline's left end at (x, y); returns the
    text's width in pixels. srgb None only measures."""
    width_px = _c_int()
    colour = (ctypes.c_uint8 * 3)(*[int(c) for c in rgb])
    if srgb is None:
        _check(library().sunlit_ldr_draw_text(None, 0, 0, 0, 0, int(height_px),
                                              colour, str(text).encode(),
                                              ctypes.byref(width_px)))
        return width_px.value
    if (srgb.dtype != np.uint8 or srgb.ndim != 3 or srgb.shape[2] != 3
            or not srgb.flags.c_contiguous or not srgb.flags.writeable):
        raise ValueError("srgb must be a writable C-contiguous H x W x 3 uint8 "
                         "array, got %s %s" % (srgb.dtype, srgb.shape))
    _check(library().sunlit_ldr_draw_text(
        srgb.ctypes.data, srgb.shape[1], srgb.shape[0], int(x), int(y),
        int(height_px), colour, str(text).encode(), ctypes.byref(width_px)))
    return width_px.value


# ---- world lighting (the add-on's sun panel) -----------------------------------


def analysis_warning_text(name):
    """The sentence explaining an analysis warning (sunlit_warning_text), by
    its name as analyze() lists it."""
    lib = library()
    for bit in _WARNING_BITS:
        found = lib.sunlit_warning_name(bit)
        if found is not None and found.decode() == name:
            return lib.sunlit_warning_text(bit).decode()
    raise KeyError(name)


# ---- enum mirrors --------------------------------------------------------------
# Each table of named values above holds the numbers of a public enum. When
# the library loads, every number here is compared with the library's own
# (sunlit_enum_constant, compiled from the header's constants), and a
# difference refuses to load, naming the enum, the constant and both
# values. A Python name stands for the C constant named by the prefix and
# the name upper-cased, "-" read as "_", but for the names listed with
# their constant. Enums of flags (the warnings, the evidence) are not
# copied: their names and texts come from the library itself.

_ENUM_TABLES = (
    # (C enum, constants' prefix, the table, {Python name: C constant})
    ("sunlit_field_kind", "SUNLIT_FIELD_", "FIELD_KINDS", {}),
    ("sunlit_nits_source", "SUNLIT_NITS_", "NITS_SOURCES", {}),
    ("sunlit_fill_mode", "SUNLIT_FILL_", "FILL_MODES", {}),
    ("sunlit_verdict", "SUNLIT_VERDICT_", "VERDICTS", {}),
    ("sunlit_sky_condition", "SUNLIT_SKY_", "SKY_CONDITIONS",
     {"partly": "SUNLIT_SKY_PARTLY_CLOUDY"}),
    ("sunlit_local_time_kind", "SUNLIT_LOCAL_TIME_", "LOCAL_TIME_KINDS", {}),
    ("sunlit_brdf_model", "SUNLIT_BRDF_", "BRDF_MODELS", {}),
    ("sunlit_ratio_mode", "SUNLIT_RATIO_", "RATIO_MODES", {"fitted": "SUNLIT_RATIO_FITTED_SKY"}),
    ("sunlit_scene_kind", "SUNLIT_SCENE_", "SCENE_KINDS", {}),
    ("sunlit_texture_interpolation", "SUNLIT_INTERPOLATION_", "ENVIRONMENT_INTERPOLATIONS", {}),
    ("sunlit_texture_interpolation", "SUNLIT_INTERPOLATION_", "TEXTURE_INTERPOLATIONS", {}),
    ("sunlit_texture_colorspace", "SUNLIT_TEXTURE_", "TEXTURE_COLORSPACES", {}),
    ("sunlit_texture_alpha", "SUNLIT_TEXTURE_ALPHA_", "TEXTURE_ALPHA_MODES", {}),
    ("sunlit_texture_extension", "SUNLIT_EXTENSION_", "TEXTURE_EXTENSIONS", {}),
    ("sunlit_shader_input", "SUNLIT_INPUT_", "SHADER_INPUTS", {}),
    ("sunlit_shader_opcode", "SUNLIT_OP_", "SHADER_OPCODES", {}),
    ("sunlit_math_operation", "SUNLIT_MATH_", "MATH_OPERATIONS", {}),
    ("sunlit_vector_math_operation", "SUNLIT_VMATH_", "VECTOR_MATH_OPERATIONS", {}),
    ("sunlit_blend_mode", "SUNLIT_BLEND_", "BLEND_MODES", {}),
    ("sunlit_mesh_attribute_kind", "SUNLIT_MESH_ATTRIBUTE_", "MESH_ATTRIBUTE_KINDS", {}),
    ("sunlit_material_type", "SUNLIT_MATERIAL_", "MATERIAL_TYPES", {}),
    ("sunlit_fresnel_model", "SUNLIT_FRESNEL_", "FRESNEL_MODELS", {}),
    ("sunlit_metal", "SUNLIT_METAL_", "METALS", {}),
    ("sunlit_material_flags", "SUNLIT_", "_MATERIAL_FLAGS", {}),
    ("sunlit_sampler", "SUNLIT_SAMPLER_", "SAMPLERS", {}),
    ("sunlit_attribute_mode", "SUNLIT_ATTRIBUTE_", "ATTRIBUTE_MODES",
     {"vertex": "SUNLIT_ATTRIBUTE_PER_VERTEX", "corner": "SUNLIT_ATTRIBUTE_PER_CORNER"}),
    ("sunlit_bounce_ray", "SUNLIT_BOUNCE_", "BOUNCE_RAYS", {}),
    ("sunlit_lamp_type", "SUNLIT_LAMP_", "LAMP_TYPES", {}),
    ("sunlit_camera_type", "SUNLIT_CAMERA_", "CAMERA_TYPES", {}),
    ("sunlit_sensor_fit", "SUNLIT_SENSOR_FIT_", "SENSOR_FITS", {}),
    ("sunlit_render_state", "SUNLIT_RENDER_", "RENDER_STATES", {}),
    ("sunlit_pass", "SUNLIT_PASS_", "_PASS_NUMBERS", {}),
    ("sunlit_id_kind", "SUNLIT_ID_", "ID_KINDS", {}),
)


def _named_values(table):
    """A table's (name, number) pairs, whichever way it is written: name ->
    number, number -> name, or a sequence indexed by number."""
    if isinstance(table, dict):
        if all(isinstance(key, int) for key in table):
            return [(name, number) for number, name in table.items()]
        return list(table.items())
    return [(name, number) for number, name in enumerate(table)]


def _enum_mirrors():
    """[(C enum, {C constant: (number, "TABLE[name]")})] for every table of
    _ENUM_TABLES."""
    found = []
    for c_enum, prefix, table_name, exceptions in _ENUM_TABLES:
        values = {}
        for name, number in _named_values(globals()[table_name]):
            constant = exceptions.get(name, prefix + str(name).upper().replace("-", "_"))
            values[constant] = (number, "%s[%r]" % (table_name, name))
        found.append((c_enum, values))
    return found


def enum_constants(lib, c_enum):
    """The library's constants of enum `c_enum`: {name: value}. Raises
    SunlitError for a name the library does not know."""
    count = _c_int()
    status = lib.sunlit_enum_layout(c_enum.encode(), None, ctypes.byref(count))
    if status != 0:
        raise SunlitError(lib.sunlit_status_name(status).decode(),
                          lib.sunlit_last_error().decode(errors="replace"))
    constants = {}
    for index in range(count.value):
        name, value = _c_char_p(), _c_int64()
        _ = lib.sunlit_enum_constant(c_enum.encode(), index, ctypes.byref(name),
                                     ctypes.byref(value))
        constants[name.value.decode()] = value.value
    return constants


def check_enum(lib, c_enum, values):
    """Compare the numbers a table holds for enum `c_enum` ({C constant:
    (number, where)}) with the library's, and raise SunlitError
    (SUNLIT_ERROR_UNSUPPORTED) naming the first constant the library lacks
    or numbers otherwise."""
    def refuse(detail):
        raise SunlitError(
            "SUNLIT_ERROR_UNSUPPORTED",
            "the mirror of enum %s does not match libsunlit %s: %s"
            % (c_enum, lib.sunlit_version_string().decode(), detail))

    try:
        constants = enum_constants(lib, c_enum)
    except SunlitError as error:
        refuse(str(error))
    for constant, (number, where) in values.items():
        if constant not in constants:
            refuse("%s stands for %s, which the library does not have" % (where, constant))
        if constants[constant] != number:
            refuse("%s is %d; the library's %s is %d"
                   % (where, number, constant, constants[constant]))
