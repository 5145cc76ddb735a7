"""The public structs, enums and functions of native/include/ as the headers
declare them.

A small parser of the module headers (sunlit_core.h, sunlit_image.h, ...;
sunlit.h includes them all), read in sunlit.h's order:

- `typedef struct sunlit_<x> { ... } sunlit_<x>;` blocks (plain C
  declarations, one or more declarators each, arrays allowed): every struct
  with its fields in declaration order, each with its declared type and
  array length;
- `typedef enum sunlit_<x> { ... } sunlit_<x>;` blocks: every enum with its
  constants in declaration order;
- `SUNLIT_API <type> <name>(<parameters>);` prototypes: every function with
  its return type and its parameters' types.

The layout test (test_struct_layouts.py) compares them with the library's
exported layout and enum tables and with the ctypes mirrors and signatures
of addon/sunlit/native.py, so a struct, a field, an enum constant or a
function added to a header without its table entry or its mirror fails, and
so does a mirror of another type.

Run as a script, it prints the C tables of native/src/core/layouts.c and the
minimum sizes of native/src/core/struct_sizes.h from the headers (the
starting point when a struct is added; appended fields keep their struct's
minimum).
"""
import os
import re
import sys

INCLUDE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "native",
                       "include")
UMBRELLA = os.path.join(INCLUDE, "sunlit.h")

_INCLUDE_LINE = re.compile(r'^#include "(sunlit_\w+\.h)"', re.M)
_STRUCT = re.compile(r"typedef\s+struct\s+(sunlit_\w+)\s*\{(.*?)\}\s*(\w+)\s*;", re.S)
_ENUM = re.compile(r"typedef\s+enum\s+(sunlit_\w+)\s*\{(.*?)\}\s*(\w+)\s*;", re.S)
_FUNCTION = re.compile(r"SUNLIT_API\s+([^;{}()]*?)\b(sunlit_\w+)\s*\(([^;{}]*?)\)\s*;", re.S)
_FIRST = re.compile(r"^(.*?[\s\*])(\w+)\s*(\[[^\]]*\])?$", re.S)
_MORE = re.compile(r"^\s*(\**)\s*(\w+)\s*(\[[^\]]*\])?\s*$")
_PARAMETER = re.compile(r"^(.*?[\s\*])(\w+)\s*(\[[^\]]*\])?$", re.S)


def headers(umbrella=UMBRELLA):
    """The module headers sunlit.h includes, in its order (full paths)."""
    with open(umbrella, encoding="utf-8") as f:
        names = _INCLUDE_LINE.findall(f.read())
    return [os.path.join(os.path.dirname(umbrella), name) for name in names]


def _strip_comments(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", " ", text)


def _text(paths):
    if isinstance(paths, str):
        paths = headers(paths) if os.path.basename(paths) == "sunlit.h" else [paths]
    parts = []
    for path in paths:
        with open(path, encoding="utf-8") as f:
            parts.append(_strip_comments(f.read()))
    return "\n".join(parts)


def _type(text):
    """A declared type, spaces normalised: "const char *", "double"."""
    text = " ".join(text.replace("*", " * ").split())
    return text.replace("* *", "**")


def _length(bracket):
    """An array declarator's length as written ("3", "SUNLIT_X"), or None."""
    return bracket[1:-1].strip() if bracket else None


def parse_fields(path=UMBRELLA):
    """[(struct name, [(field, declared type, array length or None)])] in the
    headers' order."""
    structs = []
    for match in _STRUCT.finditer(_text(path)):
        tag, body, typedef = match.groups()
        if tag != typedef:
            raise ValueError("struct %s is typedef'd as %s" % (tag, typedef))
        fields = []
        for decl in body.split(";"):
            decl = " ".join(decl.split())
            if not decl:
                continue
            parts = decl.split(",")
            first = _FIRST.match(parts[0])
            if not first:
                raise ValueError("cannot read %r in %s" % (decl, tag))
            base = first.group(1)
            fields.append((first.group(2), _type(base), _length(first.group(3))))
            base_type = base.replace("*", "")
            for part in parts[1:]:
                more = _MORE.match(part)
                if not more:
                    raise ValueError("cannot read %r in %s" % (decl, tag))
                fields.append((more.group(2), _type(base_type + more.group(1)),
                               _length(more.group(3))))
        structs.append((tag, fields))
    return structs


def parse(path=UMBRELLA):
    """[(struct name, [field names])] in the headers' order."""
    return [(name, [field for field, _, _ in fields]) for name, fields in parse_fields(path)]


def parse_enums(path=UMBRELLA):
    """[(enum name, [constant names])] in the headers' order."""
    enums = []
    for match in _ENUM.finditer(_text(path)):
        tag, body, typedef = match.groups()
        if tag != typedef:
            raise ValueError("enum %s is typedef'd as %s" % (tag, typedef))
        names = [item.split("=")[0].strip() for item in body.split(",") if item.strip()]
        enums.append((tag, names))
    return enums


def parse_functions(path=UMBRELLA):
    """{function name: (return type, [(parameter type, array length or None)])}."""
    functions = {}
    for match in _FUNCTION.finditer(_text(path)):
        result, name, parameters = match.groups()
        parameters = " ".join(parameters.split())
        types = []
        if parameters not in ("", "void"):
            for parameter in parameters.split(","):
                found = _PARAMETER.match(parameter.strip())
                if not found:
                    raise ValueError("cannot read parameter %r of %s" % (parameter, name))
                types.append((_type(found.group(1)), _length(found.group(3))))
        functions[name] = (_type(result), types)
    return functions


def enum_names(path=UMBRELLA):
    return {name for name, _ in parse_enums(path)}


def _c_tables(structs, enums):
    known_enums = {name for name, _ in enums}
    out = []
    for name, fields in structs:
        out.append("static const sunlit__field_layout %s_fields[] = {" % name[len("sunlit_"):])
        for field, declared, length in fields:
            base = declared.replace("const ", "")
            if length is not None:
                out.append("    FIELD_ARRAY(%s, %s)," % (name, field))
            elif base in known_enums:
                out.append("    FIELD_ENUM(%s, %s, %s)," % (name, field, base))
            else:
                out.append("    FIELD(%s, %s)," % (name, field))
        out.append("};")
    out.append("")
    out.append("static const sunlit__struct_layout layouts[] = {")
    for name, _ in structs:
        out.append("    STRUCT(%s, %s_fields)," % (name, name[len("sunlit_"):]))
    out.append("};")
    out.append("")
    for name, constants in enums:
        out.append("static const sunlit__enum_constant %s_constants[] = {"
                   % name[len("sunlit_"):])
        for constant in constants:
            out.append("    CONSTANT(%s)," % constant)
        out.append("};")
    out.append("")
    out.append("static const sunlit__enum_layout enums[] = {")
    for name, _ in enums:
        out.append("    ENUM(%s, %s_constants)," % (name, name[len("sunlit_"):]))
    out.append("};")
    return "\n".join(out)


if __name__ == "__main__":
    source = sys.argv[1] if len(sys.argv) > 1 else UMBRELLA
    fields = parse_fields(source)
    print(_c_tables(fields, parse_enums(source)))
    print()
    for name, _ in fields:
        print("#define SUNLIT__MIN_SIZE_%s sizeof(%s)" % (name, name))
