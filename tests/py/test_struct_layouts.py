"""The ctypes mirrors of addon/sunlit/native.py against the library's own
layout and enum tables (sunlit_struct_layout, sunlit_struct_field_type,
sunlit_enum_constant), and all of them against the headers.

- Every `typedef struct sunlit_<x> { ... }` of the module headers has a
  layout entry with the header's fields in the header's order, each of the
  kind its declared type says (an enum field names its enum), and a mirror
  in native.py with the same fields: a struct or a field added to a header
  without them fails here.
- Every `typedef enum sunlit_<x>` has an entry with the header's constants
  in order, and every table of native.py mirroring an enum holds the
  library's numbers.
- Every mirror matches the library (sizeof, each field's offset, size and
  kind), and every function native.py declares has the header's parameters:
  a pointer to a public struct is declared as a pointer to its mirror.
- A deliberately wrong mirror (a field of the wrong type, signed for
  unsigned or int for float, a missing field, an extra field, a wrong
  tail) or a changed enum value is refused by name, and native.library()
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
HEADER_FIELDS = header_structs.parse_fields()
HEADER_ENUMS = header_structs.parse_enums()
HEADER_FUNCTIONS = header_structs.parse_functions()


def _library_structs(lib):
    return [lib.sunlit_struct_name(i).decode()
            for i in range(lib.sunlit_struct_count())]


def test_the_parser_reads_every_module_header():
    names = [os.path.basename(path) for path in header_structs.headers()]
    assert names[0] == "sunlit_core.h"
    assert {"sunlit_image.h", "sunlit_detect.h", "sunlit_sky.h", "sunlit_solar.h",
            "sunlit_brdf.h", "sunlit_render.h"} <= set(names)
    # Every header of native/include but the umbrella is included by it.
    present = sorted(name for name in os.listdir(header_structs.INCLUDE)
                     if name.endswith(".h") and name != "sunlit.h")
    assert sorted(names) == present
    assert "sunlit_status" in dict(HEADER_ENUMS)
    assert HEADER_FUNCTIONS["sunlit_scene_commit"] == ("sunlit_status", [("sunlit_scene *", None)])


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
                      "sunlit_environment_params", "sunlit_shader_program",
                      "sunlit_render_params"}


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


# ---- field types ------------------------------------------------------------

# The kind sunlit_field_kind gives each C type the headers use in a struct.
_KIND_OF_TYPE = {"int": "signed", "int32_t": "signed", "int64_t": "signed",
                 "unsigned": "unsigned", "uint32_t": "unsigned", "uint64_t": "unsigned",
                 "size_t": "unsigned", "float": "float", "double": "float", "char": "char"}


def _expected_kind(declared):
    base = declared.replace("const ", "").strip()
    if "*" in base:
        return "pointer", None
    if base in dict(HEADER_ENUMS):
        return "enum", base
    return _KIND_OF_TYPE[base], None


def test_every_field_has_the_kind_its_header_declares():
    lib = native.library()
    for name, fields in HEADER_FIELDS:
        types = native.struct_field_types(lib, name)
        for (field, declared, length), (lib_field, kind, _, count, enum) in zip(fields, types):
            assert field == lib_field, name
            assert (kind, enum) == _expected_kind(declared), (name, field, declared)
            if length is None:
                assert count == 1, (name, field)
            else:
                assert count > 1 and (not length.isdigit() or count == int(length)), \
                    (name, field, length, count)


def test_no_enum_choice_is_a_plain_int():
    # Every field documented as holding "a sunlit_<enum>" is of that enum
    # type (sunlit_render_params.sampler was an int).
    for name, fields in HEADER_FIELDS:
        for field, declared, _ in fields:
            if field in ("sampler", "interpolation", "fresnel_schlick"):
                assert declared in dict(HEADER_ENUMS), (name, field, declared)


@pytest.mark.parametrize("swap, words", [
    # Same offset and size, another kind: only the type check sees these.
    (("u", ctypes.c_int64), ["'u'", "signed", "float"]),
    (("score", ctypes.c_uint64), ["'score'", "unsigned", "float"]),
])
def test_a_mirror_of_another_type_with_the_same_size_is_refused(swap, words):
    fields = [swap if f[0] == swap[0] else f for f in _PIXEL]
    with pytest.raises(native.SunlitError) as error:
        native.check_mirror(native.library(), _wrong(fields))
    for word in ["sunlit_sky_pixel"] + words:
        assert word in str(error.value), (word, str(error.value))


def test_signed_for_unsigned_is_refused():
    native.check_mirror(native.library(), _wrong(native._DeviceParams._fields_,
                                                 "sunlit_device_params"))
    wrong = [(f, ctypes.c_uint if f == "thread_count" else t)
             for f, t in native._DeviceParams._fields_]
    with pytest.raises(native.SunlitError) as error:
        native.check_mirror(native.library(), _wrong(wrong, "sunlit_device_params"))
    assert "'thread_count' is unsigned" in str(error.value)
    assert "library's is signed" in str(error.value)


def test_an_array_of_another_length_is_refused():
    fields = [(f, ctypes.c_double * 32 if f == "energy_by_depth" else t)
              for f, t in native._RenderStats._fields_]
    fields.append(("padding", ctypes.c_double))  # the same size in all
    with pytest.raises(native.SunlitError) as error:
        native.check_mirror(native.library(), _wrong(fields, "sunlit_render_stats"))
    assert "energy_by_depth" in str(error.value) or "padding" in str(error.value)


def test_an_enum_field_is_an_integer_of_the_enum_size():
    fields = [(f, ctypes.c_float if f == "sampler" else t)
              for f, t in native._RenderParams._fields_]
    with pytest.raises(native.SunlitError) as error:
        native.check_mirror(native.library(), _wrong(fields, "sunlit_render_params"))
    assert "'sampler'" in str(error.value)
    assert "sunlit_sampler" in str(error.value)


# ---- enums ------------------------------------------------------------------


def _library_enums(lib):
    return [lib.sunlit_enum_name(i).decode() for i in range(lib.sunlit_enum_count())]


def test_every_header_enum_has_the_library_constants_in_order():
    lib = native.library()
    assert _library_enums(lib) == [name for name, _ in HEADER_ENUMS]
    for name, constants in HEADER_ENUMS:
        assert list(native.enum_constants(lib, name)) == constants, name
    size = ctypes.c_size_t()
    assert lib.sunlit_enum_layout(b"sunlit_sampler", ctypes.byref(size), None) == 0
    assert size.value == ctypes.sizeof(ctypes.c_int)
    assert native.enum_constants(lib, "sunlit_status")["SUNLIT_ERROR_BUSY"] == 9
    assert native.enum_constants(lib, "sunlit_warning")["SUNLIT_WARN_NEGATIVE_PIXELS"] == 2


def test_every_mirrored_table_holds_the_library_numbers():
    lib = native.library()
    mirrored = set()
    for c_enum, values in native._enum_mirrors():
        native.check_enum(lib, c_enum, values)  # raises on any difference
        mirrored.add(c_enum)
        # Each table covers its enum (but a *_COUNT sentinel): a constant
        # added to the header without its name here fails.
        constants = native.enum_constants(lib, c_enum)
        missing = {c for c in constants if not c.endswith("_COUNT")} - set(values)
        assert not missing, (c_enum, missing)
    # The enums native.py does not copy: flags and kinds whose names and
    # texts come from the library (sunlit_warning_name,
    # sunlit_sun_day_kind_name, ...), the status (sunlit_status_name), and
    # the BRDF axis (its three values are the axes' order, 0 .. 2).
    assert set(dict(HEADER_ENUMS)) - mirrored == {
        "sunlit_status", "sunlit_warning", "sunlit_scene_evidence",
        "sunlit_correction_warning", "sunlit_brdf_axis", "sunlit_sun_day_kind"}


def test_a_changed_enum_value_is_refused_by_name(monkeypatch):
    lib = native.library()
    monkeypatch.setitem(native.SAMPLERS, "sobol", 2)
    values = dict(native._enum_mirrors())["sunlit_sampler"]
    with pytest.raises(native.SunlitError) as error:
        native.check_enum(lib, "sunlit_sampler", values)
    assert error.value.status == "SUNLIT_ERROR_UNSUPPORTED"
    for word in ("sunlit_sampler", "SAMPLERS['sobol'] is 2", "SUNLIT_SAMPLER_SOBOL is 1"):
        assert word in str(error.value), (word, str(error.value))


def test_a_name_the_library_lacks_is_refused():
    with pytest.raises(native.SunlitError) as error:
        native.check_enum(native.library(), "sunlit_lamp_type",
                          {"SUNLIT_LAMP_TORCH": (5, "LAMP_TYPES['torch']")})
    assert "SUNLIT_LAMP_TORCH" in str(error.value)


def test_the_library_refuses_to_load_with_a_wrong_enum(monkeypatch):
    native.library()
    monkeypatch.setitem(native.LAMP_TYPES, "sun", 7)
    monkeypatch.setattr(native, "_lib", None)
    with pytest.raises(native.SunlitError) as error:
        native.library()
    assert "LAMP_TYPES['sun'] is 7" in str(error.value)
    assert native._lib is None
    monkeypatch.undo()
    assert native.library() is not None


# ---- function signatures ------------------------------------------------------

_HANDLES = {"sunlit_device", "sunlit_image", "sunlit_extraction", "sunlit_brdf",
            "sunlit_material", "sunlit_shader", "sunlit_environment", "sunlit_texture",
            "sunlit_scene", "sunlit_render"}
_SIMPLE = {"int": ctypes.c_int, "unsigned": ctypes.c_uint, "double": ctypes.c_double,
           "float": ctypes.c_float, "size_t": ctypes.c_size_t, "int64_t": ctypes.c_int64,
           "uint64_t": ctypes.c_uint64, "uint32_t": ctypes.c_uint32,
           "int32_t": ctypes.c_int32, "uint8_t": ctypes.c_uint8}


def _accepted(declared, length, mirrors):
    """The ctypes types that pass a parameter of C type `declared` rightly."""
    base = declared.replace("const ", "").strip()
    if length is not None:
        base += " *"  # an array parameter is a pointer (C11 6.7.6.3p7)
    stars, name = base.count("*"), base.replace("*", "").strip()
    enums = dict(HEADER_ENUMS)
    if stars == 0:
        if name == "void":
            return [None]
        if name in enums:
            return [ctypes.c_int, ctypes.c_uint]
        return [_SIMPLE[name]]
    if stars == 1:
        if name in _HANDLES or name == "void":
            return [ctypes.c_void_p]
        if name in mirrors:
            return [ctypes.POINTER(mirrors[name])]
        if name == "char":
            return [ctypes.c_char_p, ctypes.POINTER(ctypes.c_char)]
        if name in enums:
            return [ctypes.POINTER(ctypes.c_int)]
        element = _SIMPLE[name]
        accepted = [ctypes.POINTER(element), ctypes.c_void_p]  # numbers, or numpy data
        if length is not None and length.isdigit():
            accepted.append(element * int(length))
        return accepted
    if name in _HANDLES:
        return [ctypes.POINTER(ctypes.c_void_p)]
    if name == "char":
        return [ctypes.POINTER(ctypes.c_char_p)]
    return [ctypes.c_void_p, ctypes.POINTER(ctypes.POINTER(_SIMPLE.get(name, ctypes.c_void_p)))]


def test_every_declared_function_has_the_header_signature():
    lib = native.library()
    mirrors = {cls._c_name: cls for cls in native._mirrors()}
    declared = dict(native._DECLARATIONS, **native._DEVICE_DECLARATIONS)
    assert len(declared) > 200
    for name in declared:
        assert name in HEADER_FUNCTIONS, "%s is not in the headers" % name
        result, parameters = HEADER_FUNCTIONS[name]
        function = getattr(lib, name)
        assert function.restype in _accepted(result, None, mirrors), (name, "result")
        assert len(function.argtypes) == len(parameters), name
        for index, (argtype, (c_type, length)) in enumerate(zip(function.argtypes, parameters)):
            assert argtype in _accepted(c_type, length, mirrors), (name, index, c_type, argtype)


def test_a_struct_argument_of_another_type_is_refused_by_ctypes():
    # Declared with its mirror's type, a struct argument cannot be another
    # struct (it was c_void_p, which took any pointer).
    lib = native.library()
    wrong = native._SunPosition()
    with pytest.raises(ctypes.ArgumentError):
        lib.sunlit_daylight_compute(30.0, 172, 0, ctypes.byref(wrong))
