"""The public structs of native/include/sunlit.h as the header declares them.

A small parser of the header's `typedef struct sunlit_<x> { ... } sunlit_<x>;`
blocks (plain C declarations, one or more declarators each, arrays allowed):
it lists every struct with its field names in declaration order. The layout
test (test_struct_layouts.py) compares it with the library's exported layout
table and with the ctypes mirrors of addon/sunlit/native.py, so a struct or
a field added to the header without a layout entry or a mirror fails.

Run as a script, it prints the C table of native/src/core/layouts.c and the
minimum sizes of native/src/core/struct_sizes.h from the header (the
starting point when a struct is added; appended fields keep their
struct's minimum).
"""
import os
import re
import sys

HEADER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "native",
                      "include", "sunlit.h")

_STRUCT = re.compile(r"typedef\s+struct\s+(sunlit_\w+)\s*\{(.*?)\}\s*(\w+)\s*;", re.S)
_FIRST = re.compile(r"^(.*?[\s\*])(\w+)\s*(\[[^\]]*\])?$", re.S)
_MORE = re.compile(r"^\s*\**\s*(\w+)\s*(\[[^\]]*\])?\s*$")


def _strip_comments(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", " ", text)


def parse(path=HEADER):
    """[(struct name, [field names])] in the header's order."""
    with open(path, encoding="utf-8") as f:
        text = _strip_comments(f.read())
    structs = []
    for match in _STRUCT.finditer(text):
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
            fields.append(first.group(2))
            for part in parts[1:]:
                more = _MORE.match(part)
                if not more:
                    raise ValueError("cannot read %r in %s" % (decl, tag))
                fields.append(more.group(1))
        structs.append((tag, fields))
    return structs


def _c_table(structs):
    out = []
    for name, fields in structs:
        out.append("static const sunlit__field_layout %s_fields[] = {" % name[len("sunlit_"):])
        for field in fields:
            out.append("    FIELD(%s, %s)," % (name, field))
        out.append("};")
    out.append("")
    out.append("static const sunlit__struct_layout layouts[] = {")
    for name, _ in structs:
        out.append("    STRUCT(%s, %s_fields)," % (name, name[len("sunlit_"):]))
    out.append("};")
    return "\n".join(out)


if __name__ == "__main__":
    structs = parse(sys.argv[1] if len(sys.argv) > 1 else HEADER)
    print(_c_table(structs))
    print()
    for name, _ in structs:
        print("#define SUNLIT__MIN_SIZE_%s sizeof(%s)" % (name, name))
