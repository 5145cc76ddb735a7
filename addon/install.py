"""Install the Sunlit add-on into a Blender's user add-ons, and build its zip.

Not part of the add-on (it is not copied into it): build.sh runs it.

    python3 addon/install.py zip  --source addon/sunlit --library build/libsunlit.so --output Z.zip
    python3 addon/install.py copy --source addon/sunlit --library build/libsunlit.so --into DIR
    blender -b --python-exit-code 1 -P addon/install.py -- enable --expect DIR/sunlit
    venv/bin/python addon/install.py enable --expect DIR/sunlit      (the bpy module)

`copy` puts a COPY (not a link: a checkout deleted after CI would leave a
link dangling) of the add-on with the library in lib/ at DIR/sunlit. The new
copy is written whole in a temporary folder beside it, then exchanged with
the old one in one atomic renameat2(RENAME_EXCHANGE) (Linux 3.15), so a
Blender starting meanwhile sees the old copy or the new one, never half of
either; the old copy is then deleted.

`enable` runs inside Blender WITHOUT --factory-startup (the factory
preferences saved would replace the user's): it enables the add-on in the
user's preferences and saves them, so `blender -b file.blend -E SUNLIT`
finds the engine. Under the bpy module, which starts from factory settings,
it first reads the user's preferences. It fails (exit 1) when the module
Blender loads is not the copy at --expect.
"""

import argparse
import ast
import ctypes
import ctypes.util
import os
import shutil
import sys
import tempfile
import zipfile

PACKAGE = "sunlit"
# Left out of copies and of the zip: byte code, and a library in the source
# tree (the one given by --library is the one installed).
SKIP_DIRS = {"__pycache__", "lib"}
SKIP_SUFFIXES = (".pyc", ".pyo", ".so")


def addon_version(source):
    """bl_info["version"] of the add-on at `source`, as "x.y.z", read
    without importing it (it imports bpy)."""
    with open(os.path.join(source, "__init__.py"), encoding="utf-8") as f:
        tree = ast.parse(f.read())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "bl_info" for t in node.targets):
            return ".".join(str(n) for n in ast.literal_eval(node.value)["version"])
    raise ValueError("%s/__init__.py has no bl_info" % source)


def _files(source):
    """(absolute path, path relative to source) of every file to ship."""
    for folder, dirs, names in os.walk(source):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS)
        for name in sorted(names):
            if name.endswith(SKIP_SUFFIXES):
                continue
            path = os.path.join(folder, name)
            yield path, os.path.relpath(path, source)


def _check_library(library):
    if not os.path.isfile(library):
        raise FileNotFoundError("%s not found: build it with ./build.sh" % library)


def _exchange(a, b):
    """Swap two paths atomically (renameat2 RENAME_EXCHANGE); False when the
    C library or the file system cannot."""
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        return False
    at_fdcwd, rename_exchange = -100, 2  # <fcntl.h>, <linux/fs.h>
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_uint]
    return renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0


def copy_addon(source, library, into):
    """Install source + library as into/sunlit; returns that path."""
    _check_library(library)
    os.makedirs(into, exist_ok=True)
    target = os.path.join(into, PACKAGE)
    fresh = tempfile.mkdtemp(prefix=".%s-new-" % PACKAGE, dir=into)
    try:
        for path, relative in _files(source):
            os.makedirs(os.path.dirname(os.path.join(fresh, relative)), exist_ok=True)
            shutil.copy2(path, os.path.join(fresh, relative))
        os.makedirs(os.path.join(fresh, "lib"))
        shutil.copy2(library, os.path.join(fresh, "lib", "libsunlit.so"))
        os.chmod(fresh, 0o755)
        if os.path.lexists(target) and not os.path.islink(target) and _exchange(fresh, target):
            shutil.rmtree(fresh)  # now the old copy
        else:
            # First install, a link left by a manual set-up, or no
            # renameat2: the old entry goes, then the new one takes its
            # name (two renames; the gap between them is all there is).
            if os.path.lexists(target):
                old = tempfile.mkdtemp(prefix=".%s-old-" % PACKAGE, dir=into)
                os.rename(target, os.path.join(old, PACKAGE))
                os.rename(fresh, target)
                shutil.rmtree(old)
            else:
                os.rename(fresh, target)
    except BaseException:
        shutil.rmtree(fresh, ignore_errors=True)
        raise
    return target


def make_zip(source, library, output):
    """The zip for Blender's Install from Disk: sunlit/ holding the add-on
    (bl_info for 3.x-4.1 and blender_manifest.toml for 4.2+) and
    lib/libsunlit.so. Written under a temporary name, then renamed."""
    _check_library(library)
    if not os.path.isfile(os.path.join(source, "blender_manifest.toml")):
        raise FileNotFoundError("%s/blender_manifest.toml is missing" % source)
    folder = os.path.dirname(os.path.abspath(output))
    os.makedirs(folder, exist_ok=True)
    handle, partial = tempfile.mkstemp(prefix=".sunlit-zip-", suffix=".zip", dir=folder)
    os.close(handle)
    try:
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
            for path, relative in _files(source):
                archive.write(path, os.path.join(PACKAGE, relative))
            archive.write(library, os.path.join(PACKAGE, "lib", "libsunlit.so"))
        os.chmod(partial, 0o644)
        os.replace(partial, output)
    except BaseException:
        os.unlink(partial)
        raise
    return output


def enable(expect):
    """Inside Blender: enable the add-on in the user's preferences, check
    that the module loaded is the copy at `expect`, save the preferences."""
    import bpy  # first: under the bpy module it puts addon_utils on the path
    import addon_utils

    if not bpy.app.binary_path:  # the bpy module: factory settings until read
        bpy.ops.wm.read_userpref()
    errors = []
    module = addon_utils.enable(PACKAGE, default_set=True, handle_error=lambda e: errors.append(e))
    if module is None or errors:
        raise RuntimeError("Blender %s could not enable %s: %s"
                           % (bpy.app.version_string, PACKAGE, errors[0] if errors else "?"))
    loaded = os.path.realpath(os.path.dirname(module.__file__))
    if expect and loaded != os.path.realpath(expect):
        raise RuntimeError("Blender %s loaded %s from %s, not the copy installed at %s "
                           "(another sunlit earlier on its path?)"
                           % (bpy.app.version_string, PACKAGE, loaded, expect))
    # The library beside it (not one named by $SUNLIT_LIBRARY) loads and
    # has the version the add-on expects.
    os.environ.pop("SUNLIT_LIBRARY", None)
    from sunlit import native

    native.library()
    bpy.ops.wm.save_userpref()
    print("sunlit %s enabled in Blender %s's preferences (%s)"
          % (".".join(map(str, module.bl_info["version"])), bpy.app.version_string, loaded))


def main(argv):
    parser = argparse.ArgumentParser(prog="install.py", description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    for name in ("zip", "copy"):
        command = commands.add_parser(name)
        command.add_argument("--source", required=True)
        command.add_argument("--library", required=True)
    commands.choices["zip"].add_argument("--output", required=True)
    commands.choices["copy"].add_argument("--into", required=True)
    commands.add_parser("version").add_argument("--source", required=True)
    commands.add_parser("enable").add_argument("--expect")
    args = parser.parse_args(argv)
    if args.command == "zip":
        print(make_zip(args.source, args.library, args.output))
    elif args.command == "copy":
        print(copy_addon(args.source, args.library, args.into))
    elif args.command == "version":
        print(addon_version(args.source))
    else:
        enable(args.expect)


if __name__ == "__main__":
    # `python addon/install.py` puts addon/ first on sys.path, where the
    # source's sunlit would hide the installed copy that enable() checks.
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != here]
    arguments = sys.argv[1:]
    if "--" in sys.argv:  # inside the Blender executable: blender ... -P install.py -- ARGS
        arguments = sys.argv[sys.argv.index("--") + 1:]
    try:
        main(arguments)
    except (OSError, RuntimeError, ValueError) as error:
        print("install.py: %s" % error, file=sys.stderr)
        sys.exit(1)
