"""The ctypes mirrors of addon/sunlit/native.py against the library's own
layout table (sunlit_struct_layout), and both against the header.

- Every `typedef struct sunlit_<x> { ... }` of sunlit.h has a layout entry
  with the header's fields in the header's order, and a mirror in native.py
  with the same fields: a struct or a field added to the header without
  them fails here.
- Every mirror matches the library (sizeof, each field's offset and size).
- A deliberately wrong mirror (a field of the wrong type, a missing field,
  an extra field, a wrong tail) is refused by name, and native.library()
  refuses to load with one.
"""
import ctypes
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
sys.path.insert(0, os.path.dirname(__file__))

from sunlit import native  # noqa: E402
import header_structs  # noqa: E402


HEADER = header_structs.parse()


def _library_structs(lib):
    return [lib.sunlit_struct_name(i).decode()
            for i in range(lib.sunlit_struct_count())]


def test_header_parser_reads_known_structs():
    structs = dict(HEADER)
    # The parser itself: a struct with several declarators on one line and
    # arrays, read field by field.
    assert structs["sunlit_image_file_info"][:5] == [
        "size", "display_x", "display_y", "display_width", "display_height"]
    assert "abbreviation" in structs["sunlit_time_zone_offset"]
    assert structs["sunlit_sky_pixel"] == [
        "size", "u", "v", "elevation_deg", "azimuth_deg", "sun_distance_deg",
        "score"]
    assert len(HEADER) >= 22  # 0.2's structs; later ones only add


# The structs whose fields grew after 0.2 (native/src/core/struct_sizes.h).
APPENDED_SINCE_0_2 = {"sunlit_compensation_params", "sunlit_compensation",
                      "sunlit_reconstruction_params", "sunlit_reconstruction",
                      "sunlit_material_params", "sunlit_mesh_params",
                      "sunlit_environment_params", "sunlit_shader_program"}


def test_every_header_struct_has_a_layout_entry():
    lib = native.library()
    assert sorted(_library_structs(lib)) == sorted(name for name, _ in HEADER)
    for name, fields in HEADER:
        size, min_size, layout = native.struct_layout(lib, name)
        assert [f for f, _, _ in layout] == fields, name
        assert fields[0] == "size" and layout[0][1] == 0
        assert layout[0][2] == ctypes.sizeof(ctypes.c_size_t)
        # 0.2 renumbered every struct: each minimum is its whole size, but
        # for the structs with fields appended since (their 0.2 size).
        if name in APPENDED_SINCE_0_2:
            # A field may fit in the old struct's tail padding (as
            # sunlit_compensation_params.force does): the size stays.
            assert min_size <= size, name
        else:
            assert min_size == size, name


def test_every_header_struct_has_a_matching_mirror():
    lib = native.library()
    mirrors = {cls._c_name: cls for cls in native._mirrors()}
    assert sorted(mirrors) == sorted(name for name, _ in HEADER)
    for name, fields in HEADER:
        cls = mirrors[name]
        assert [f for f, _ in cls._fields_] == fields, name
        native.check_mirror(lib, cls)  # raises on any difference
        # Constructed mirrors carry their size, as _init would set it.
        assert cls().size == ctypes.sizeof(cls)


def test_no_public_struct_nests_another():
    for cls in native._mirrors():
        for name, ctype in cls._fields_:
            assert not issubclass(ctype, ctypes.Structure), (cls._c_name, name)
            if issubclass(ctype, ctypes.Array):
                assert not issubclass(ctype._type_, ctypes.Structure)


def _wrong(fields, c_name="sunlit_sky_pixel"):
    return type("_Wrong", (ctypes.Structure,),
                {"_c_name": c_name, "_fields_": fields})


_PIXEL = [("size", ctypes.c_size_t), ("u", ctypes.c_double),
          ("v", ctypes.c_double), ("elevation_deg", ctypes.c_double),
          ("azimuth_deg", ctypes.c_double), ("sun_distance_deg", ctypes.c_double),
          ("score", ctypes.c_double)]


def test_a_right_mirror_passes():
    native.check_mirror(native.library(), _wrong(_PIXEL))


@pytest.mark.parametrize("fields, words", [
    # v as a float: its offset still agrees, its size does not.
    ([f if f[0] != "v" else ("v", ctypes.c_float) for f in _PIXEL],
     ["sunlit_sky_pixel", "'v'", "4 bytes"]),
    # score missing: the library's field is named.
    (_PIXEL[:-1], ["sunlit_sky_pixel", "no field 'score'"]),
    # a field the library does not have.
    (_PIXEL + [("extra", ctypes.c_int)], ["sunlit_sky_pixel", "'extra'"]),
    # the size field forgotten: every offset moves.
    (_PIXEL[1:], ["sunlit_sky_pixel", "no field 'size'"]),
    # two fields swapped: names match, offsets do not.
    ([_PIXEL[0], _PIXEL[2], _PIXEL[1]] + _PIXEL[3:],
     ["sunlit_sky_pixel", "'u'", "offset 16"]),
])
def test_a_wrong_mirror_is_refused_by_name(fields, words):
    with pytest.raises(native.SunlitError) as error:
        native.check_mirror(native.library(), _wrong(fields))
    assert error.value.status == "SUNLIT_ERROR_UNSUPPORTED"
    for word in words:
        assert word in str(error.value), (word, str(error.value))


def test_a_mirror_of_an_unknown_struct_is_refused():
    with pytest.raises(native.SunlitError) as error:
        native.check_mirror(native.library(),
                            _wrong(_PIXEL, c_name="sunlit_no_such_struct"))
    assert "sunlit_no_such_struct" in str(error.value)


def test_the_library_refuses_to_load_with_a_wrong_mirror(monkeypatch):
    native.library()
    wrong = _wrong(_PIXEL[:3], c_name="sunlit_sky_pixel")
    monkeypatch.setattr(native, "_mirrors", lambda: [wrong])
    monkeypatch.setattr(native, "_lib", None)
    with pytest.raises(native.SunlitError) as error:
        native.library()
    assert "sunlit_sky_pixel" in str(error.value)
    assert "elevation_deg" in str(error.value)
    assert native._lib is None  # nothing half-loaded is kept
    monkeypatch.undo()
    assert native.library() is not None


def test_a_wrong_size_field_is_refused_through_the_binding():
    # The library's own check, seen from Python: a mirror whose size field
    # is not set (0) is refused naming the struct.
    out = native._Daylight()
    out.size = 0
    status = native.library().sunlit_daylight_compute(
        30.0, 0, 0, ctypes.byref(out))
    assert status != 0
    assert b"sunlit_daylight.size" in native.library().sunlit_last_error()
