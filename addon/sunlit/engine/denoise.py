"""Render properties > Denoise: Intel Open Image Denoise, the one Blender
itself ships, called through ctypes (no Python binding of it comes with
Blender, and Debian packages none). Fed as Cycles feeds it (Cycles'
integrator/denoiser_oidn.cpp): the beauty, and the Denoising Albedo and
Normal passes as auxiliary images, "hdr" on; the prefilter options are
Cycles' (None: the auxiliary images taken as clean, "cleanAux" on; Fast:
taken noisy, OIDN filters them with the beauty; Accurate: each auxiliary
image denoised first by a filter of its own, then "cleanAux" on).

Where Blender's build has no OpenImageDenoise (bpy.app.build_options.
openimagedenoise false: Debian's 3.4.1; 5.0 has no such flag, and the
library is looked for), available() says why, the panel shows it and the
render reports it once; the image stays as rendered.

OIDN's C API (include/OpenImageDenoise/oidn.h): a device, a filter "RT"
with images "color", "albedo", "normal" and "output" shared from the
caller's float32 arrays (OIDN_FORMAT_FLOAT3), committed, executed, and the
device's error read after each step.
"""

import ctypes
import os
import sys

import bpy
import numpy as np

OIDN_DEVICE_TYPE_CPU = 1  # oidn.h, OIDNDeviceType
OIDN_FORMAT_FLOAT3 = 3  # oidn.h, OIDNFormat
OIDN_ERROR_NONE = 0

_library = None
_why_not = None


class DenoiseError(Exception):
    pass


def _candidates():
    """Where a Blender keeps its libOpenImageDenoise: beside the bpy
    module (PyPI's bpy: bpy/lib/), or in the Blender binary's lib folder
    (the official Linux builds), or the system's search path."""
    names = {"linux": ["libOpenImageDenoise.so.2", "libOpenImageDenoise.so.1",
                       "libOpenImageDenoise.so"],
             "darwin": ["libOpenImageDenoise.2.dylib", "libOpenImageDenoise.dylib"],
             "win32": ["OpenImageDenoise.dll"]}.get(sys.platform, ["libOpenImageDenoise.so"])
    folders = []
    module = getattr(bpy, "__file__", None)
    if module:
        folders.append(os.path.join(os.path.dirname(module), "lib"))
    binary = getattr(bpy.app, "binary_path", "") or ""
    if binary:
        folders.append(os.path.join(os.path.dirname(binary), "lib"))
    for folder in folders:
        for name in names:
            path = os.path.join(folder, name)
            if os.path.exists(path):
                yield path
    yield from names  # the loader's own search


def _function(lib, names, restype, argtypes):
    """The first of `names` the library exports (OIDN 2.2 renamed the
    1b / 1i setters to Bool / Int), typed."""
    for name in names:
        function = getattr(lib, name, None)
        if function is not None:
            function.restype = restype
            function.argtypes = argtypes
            return function
    raise DenoiseError("the library has none of %s" % ", ".join(names))


def _load():
    p, c = ctypes.c_void_p, ctypes.c_char_p
    last = None
    for path in _candidates():
        try:
            lib = ctypes.CDLL(path)
        except OSError as error:
            last = error
            continue
        api = {
            "new_device": _function(lib, ["oidnNewDevice"], p, [ctypes.c_int]),
            "commit_device": _function(lib, ["oidnCommitDevice"], None, [p]),
            "device_error": _function(lib, ["oidnGetDeviceError"], ctypes.c_int,
                                      [p, ctypes.POINTER(c)]),
            "release_device": _function(lib, ["oidnReleaseDevice"], None, [p]),
            "set_device_int": _function(lib, ["oidnSetDeviceInt", "oidnSetDevice1i"], None,
                                        [p, c, ctypes.c_int]),
            "new_filter": _function(lib, ["oidnNewFilter"], p, [p, c]),
            "set_image": _function(lib, ["oidnSetSharedFilterImage"], None,
                                   [p, c, p, ctypes.c_int, ctypes.c_size_t, ctypes.c_size_t,
                                    ctypes.c_size_t, ctypes.c_size_t, ctypes.c_size_t]),
            "set_bool": _function(lib, ["oidnSetFilterBool", "oidnSetFilter1b"], None,
                                  [p, c, ctypes.c_bool]),
            "commit_filter": _function(lib, ["oidnCommitFilter"], None, [p]),
            "execute_filter": _function(lib, ["oidnExecuteFilter"], None, [p]),
            "release_filter": _function(lib, ["oidnReleaseFilter"], None, [p]),
        }
        api["path"] = path
        return api
    raise DenoiseError("no libOpenImageDenoise found (%s)" % last)


def available():
    """(True, library path) or (False, why not), found once."""
    global _library, _why_not
    if _library is not None:
        return True, _library["path"]
    if _why_not is not None:
        return False, _why_not
    # Blender 3.x says whether it has it (build_options.openimagedenoise);
    # 5.0 no longer has the flag (its Cycles always links OIDN): there the
    # library is looked for.
    if getattr(bpy.app.build_options, "openimagedenoise", None) is False:
        _why_not = ("this Blender %s is built without OpenImageDenoise "
                    "(bpy.app.build_options.openimagedenoise is off)" % bpy.app.version_string)
        return False, _why_not
    try:
        _library = _load()
    except (DenoiseError, AttributeError) as error:
        _why_not = "OpenImageDenoise could not be loaded: %s" % error
        return False, _why_not
    return True, _library["path"]


class _Device:
    """An OIDN CPU device for one denoise, released on exit."""

    def __init__(self, api, threads):
        self.api = api
        self.handle = api["new_device"](OIDN_DEVICE_TYPE_CPU)
        self.check("creating a device")
        if threads > 0:
            api["set_device_int"](self.handle, b"numThreads", int(threads))
        api["commit_device"](self.handle)
        self.check("committing the device")

    def check(self, what):
        message = ctypes.c_char_p()
        code = self.api["device_error"](self.handle, ctypes.byref(message))
        if code != OIDN_ERROR_NONE:
            text = message.value.decode("utf-8", "replace") if message.value else "no message"
            raise DenoiseError("OpenImageDenoise failed %s: error %d, %s" % (what, code, text))

    def run(self, images, flags, what):
        """Filter "RT" over `images` ({name: H x W x 3 float32 C array}, the
        output among them) with boolean `flags`."""
        api = self.api
        handle = api["new_filter"](self.handle, b"RT")
        self.check("creating a filter (%s)" % what)
        try:
            for name, array in images.items():
                height, width = array.shape[:2]
                api["set_image"](handle, name.encode(), array.ctypes.data, OIDN_FORMAT_FLOAT3,
                                 width, height, 0, 0, 0)
            for name, value in flags.items():
                api["set_bool"](handle, name.encode(), bool(value))
            api["commit_filter"](handle)
            self.check("committing the filter (%s)" % what)
            api["execute_filter"](handle)
            self.check("denoising (%s)" % what)
        finally:
            api["release_filter"](handle)

    def close(self):
        if self.handle:
            self.api["release_device"](self.handle)
            self.handle = None


def _rgb(array):
    return np.ascontiguousarray(np.nan_to_num(array[..., :3], nan=0.0, posinf=0.0, neginf=0.0),
                                dtype=np.float32)


def denoise(combined, albedo, normal, prefilter="ACCURATE", input_passes="RGB_ALBEDO_NORMAL",
            threads=0):
    """The combined pass (H x W x 4, premultiplied; alpha kept) denoised,
    as a new array. prefilter and input_passes take Cycles' identifiers
    (NONE / FAST / ACCURATE; RGB / RGB_ALBEDO / RGB_ALBEDO_NORMAL).
    Raises DenoiseError when the library is missing or fails."""
    ok, why = available()
    if not ok:
        raise DenoiseError(why)
    device = _Device(_library, threads)
    try:
        colour = _rgb(combined)
        images = {"color": colour}
        flags = {"hdr": True}
        aux = []
        if input_passes in ("RGB_ALBEDO", "RGB_ALBEDO_NORMAL"):
            aux.append(("albedo", _rgb(albedo)))
        if input_passes == "RGB_ALBEDO_NORMAL":
            aux.append(("normal", _rgb(normal)))
        for name, image in aux:
            if prefilter == "ACCURATE":
                # OIDN's prefiltering: each auxiliary image through its own
                # filter first, then the beauty told they are clean.
                clean = np.empty_like(image)
                device.run({name: image, "output": clean}, {}, "the %s prefilter" % name)
                image = clean
            images[name] = image
        if aux and prefilter in ("NONE", "ACCURATE"):
            # None: the auxiliary images are clean as they are; Fast: OIDN
            # takes them noisy (cleanAux off), Cycles' three meanings.
            flags["cleanAux"] = True
        output = np.empty_like(colour)
        images["output"] = output
        device.run(images, flags, "the beauty")
    finally:
        device.close()
    out = np.array(combined, dtype=np.float32, copy=True)
    out[..., :3] = output
    return out
