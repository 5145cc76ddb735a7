"""ctypes binding of the Sunlit C library: the only module that uses ctypes.

Everything else in the add-on and the Python tests goes through the classes
and functions here. Failures of the library raise SunlitError with the
library's own message (which names the file and the problem).

The library is looked up, in order: $SUNLIT_LIBRARY; lib/libsunlit.so beside
this file (an installed add-on); build/libsunlit.so of the source tree.
"""

import ctypes
import os

import numpy as np

# The version this module was written against (sunlit.h SUNLIT_VERSION_*).
# The major and minor numbers must match the loaded library.
EXPECTED_VERSION = (0, 1)


class SunlitError(RuntimeError):
    """A library call failed; .status is the sunlit_status name."""

    def __init__(self, status, message):
        super().__init__(message or status)
        self.status = status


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
        lib = ctypes.CDLL(_library_path())
        _declare_all(lib)
        number = lib.sunlit_version_number()
        found = (number // 10000, number // 100 % 100)
        if found != EXPECTED_VERSION:
            raise SunlitError(
                "SUNLIT_ERROR_UNSUPPORTED",
                "libsunlit %s does not match this add-on (expects %d.%d.x)"
                % (lib.sunlit_version_string().decode(), *EXPECTED_VERSION))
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
        raise SunlitError(name, message)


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


class _DetectParams(ctypes.Structure):
    _fields_ = [("t1_factor", _c_double), ("t3_factor", _c_double),
                ("radius_deg", _c_double), ("hemisphere_factor", _c_double),
                ("min_seed_luminance", _c_double),
                ("max_sources", _c_int), ("fill", _c_int),
                ("clip_tolerance", _c_double)]


class _Source(ctypes.Structure):
    _fields_ = [("direction", _c_double * 3), ("elevation_deg", _c_double),
                ("azimuth_deg", _c_double), ("angular_radius_deg", _c_double),
                ("solid_angle_sr", _c_double), ("pixels", _c_int64),
                ("irradiance_rgb", _c_double * 3),
                ("illuminance_normal_lx", _c_double),
                ("illuminance_h_lx", _c_double), ("peak_luminance", _c_double),
                ("clipped", _c_int)]


class _Analysis(ctypes.Structure):
    _fields_ = [("width", _c_int), ("height", _c_int),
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
                ("warnings", ctypes.c_uint)]


_DECLARATIONS = {
    # core
    "sunlit_version_number": (ctypes.c_uint, []),
    "sunlit_version_string": (_c_char_p, []),
    "sunlit_status_name": (_c_char_p, [_c_int]),
    "sunlit_last_error": (_c_char_p, []),
    "sunlit_clear_error": (None, []),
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
    "sunlit_image_horizontal_illuminance": (_c_int, [_c_void_p, _c_double_p]),
    "sunlit_equirect_direction": (None, [_c_double, _c_double, _c_double * 3]),
    "sunlit_equirect_uv": (None, [_c_double * 3, _c_double_p, _c_double_p]),
    "sunlit_equirect_pixel_solid_angle": (_c_double, [_c_int, _c_int, _c_int]),
    # detect
    "sunlit_detect_params_init": (None, [ctypes.POINTER(_DetectParams)]),
    "sunlit_detect": (_c_int, [_c_void_p, ctypes.POINTER(_DetectParams),
                               ctypes.POINTER(_c_void_p)]),
    "sunlit_extraction_destroy": (None, [_c_void_p]),
    "sunlit_extraction_source_count": (_c_int, [_c_void_p]),
    "sunlit_extraction_source": (_c_int, [_c_void_p, _c_int,
                                          ctypes.POINTER(_Source)]),
    "sunlit_extraction_residual": (_c_void_p, [_c_void_p]),
    "sunlit_extraction_region": (_c_int, [_c_void_p, _c_int,
                                          ctypes.POINTER(_c_int64), _c_int64,
                                          ctypes.POINTER(_c_int64)]),
    "sunlit_extraction_segment_means": (_c_int, [_c_void_p, _c_double * 16]),
    "sunlit_extraction_write_overlay": (_c_int, [_c_void_p, _c_void_p,
                                                 _c_char_p]),
    # analyze
    "sunlit_analyze": (_c_int, [_c_void_p, _c_void_p,
                                ctypes.POINTER(_Analysis)]),
    "sunlit_warning_text": (_c_char_p, [_c_int]),
    "sunlit_verdict_name": (_c_char_p, [_c_int]),
}


def _declare_all(lib):
    for name, (restype, argtypes) in _DECLARATIONS.items():
        function = getattr(lib, name)
        function.restype = restype
        function.argtypes = argtypes


# ---- images ----------------------------------------------------------------

NITS_SOURCES = {0: "default", 1: "file", 2: "caller"}


class Image:
    """A sunlit_image handle. Build one with Image.load(path) or
    Image.from_array(rgb) (an H x W x 3 float array, top row first)."""

    def __init__(self, handle, owned=True):
        self._handle = _c_void_p(handle)
        self._owned = owned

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

    def close(self):
        if self._handle and self._handle.value and self._owned:
            library().sunlit_image_destroy(self._handle)
        self._handle = _c_void_p()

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


def pixel_solid_angle(width, height, row):
    return library().sunlit_equirect_pixel_solid_angle(width, height, row)
