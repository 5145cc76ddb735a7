"""Run inside Blender (tests/blender/run.py runs it under both lanes):
    blender -b --factory-startup --python-exit-code 1 -P this
    VENV/bin/python this                        (the bpy module)

The add-on's life in a Blender's preferences:
- enabled and disabled twice through addon_utils: each enable registers
  its operators (and the engine, properties, handlers of its packages);
  each disable leaves Blender's registry exactly as it was before the first
  enable (no class, property, handler, operator or key map item left), and
  the second enable works like the first;
- the zip build.sh writes installs through bpy.ops.preferences.addon_install
  into a temporary user configuration (BLENDER_USER_CONFIG and
  BLENDER_USER_SCRIPTS of a child Blender of the same kind), enables, uses
  the library it carries, and is still enabled when the next Blender starts
  with those preferences; under 4.2+ it also installs as an extension;
- the copy build.sh installed into this user's add-ons is the source's
  (not stale) and enabled in this user's preferences.
"""

# tests/blender/run.py runs this in a process of its own, not a shared one:
OWN_PROCESS = "it installs the add-on into the user's add-ons and preferences"

import filecmp
import importlib.util
import os
import subprocess
import sys
import tempfile

import bpy

ROOT = os.path.abspath(os.environ.get("SUNLIT_ROOT",
                                      os.path.join(os.path.dirname(__file__), "..", "..")))
SOURCE = os.path.join(ROOT, "addon", "sunlit")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import addon_utils  # noqa: E402  (after bpy: the module build puts it on the path)
import blender_probe  # noqa: E402

CHILD = blender_probe.script_args()[:1] in (["child-install"], ["child-enabled"],
                                            ["child-extension"])
if not CHILD:  # a child tests an installed copy, which the source would hide
    sys.path.insert(0, os.path.join(ROOT, "addon"))

OPERATORS = ("analyze_world", "extract_sun", "restore_world")  # fixed names (docs/addon.md)
# The ID types whose properties an add-on may extend.
EXTENDED = ("Scene", "World", "Material", "Object", "Light", "Camera", "Mesh", "Image",
            "WindowManager", "ViewLayer")


def install_module():
    """addon/install.py, which build.sh runs, as a module (addon_version,
    _files)."""
    spec = importlib.util.spec_from_file_location("sunlit_install",
                                                  os.path.join(ROOT, "addon", "install.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def registry():
    """What an add-on can add to Blender, as comparable sets."""
    handlers = set()
    for name in dir(bpy.app.handlers):
        functions = getattr(bpy.app.handlers, name)
        if isinstance(functions, list):
            handlers |= {(name, getattr(f, "__module__", ""), getattr(f, "__name__", repr(f)))
                         for f in functions}
    properties = {(t, p) for t in EXTENDED for p in getattr(bpy.types, t).bl_rna.properties.keys()}
    keymap_items = set()
    keyconfig = bpy.context.window_manager.keyconfigs.addon
    if keyconfig is not None:
        keymap_items = {(km.name, item.idname) for km in keyconfig.keymaps
                        for item in km.keymap_items}
    engines = {getattr(e, "bl_idname", e.__name__) for e in bpy.types.RenderEngine.__subclasses__()
               if getattr(e, "is_registered", False)}
    return {"types": set(dir(bpy.types)), "properties": properties, "handlers": handlers,
            "operators": set(dir(bpy.ops.sunlit)), "keymap items": keymap_items,
            "engines": engines}


def difference(before, after):
    return {key: sorted(map(str, after[key] ^ before[key]))
            for key in before if after[key] != before[key]}


def case_enable_disable_twice(checks):
    before = registry()
    for attempt in (1, 2):
        errors = []
        module = addon_utils.enable("sunlit", default_set=True, handle_error=errors.append)
        checks.check("enable %d: no error" % attempt, module is not None and not errors, errors)
        checks.check("enable %d: the source's add-on" % attempt, module is not None
                     and os.path.dirname(os.path.realpath(module.__file__)) == SOURCE,
                     module and module.__file__)
        enabled = registry()
        checks.check("enable %d: its operators are there" % attempt,
                     set(OPERATORS) <= enabled["operators"], sorted(enabled["operators"]))
        added = difference(before, enabled)
        checks.check("enable %d: it adds to the registry" % attempt, added, added)
        if os.path.isdir(os.path.join(SOURCE, "engine")):
            checks.check("enable %d: the engine SUNLIT is registered" % attempt,
                         "SUNLIT" in enabled["engines"], sorted(enabled["engines"]))
            scene = bpy.context.scene
            scene.render.engine = "SUNLIT"
            checks.check("enable %d: scene.render.engine = 'SUNLIT' takes" % attempt,
                         scene.render.engine == "SUNLIT")
            scene.render.engine = "CYCLES"
        if attempt == 2:
            checks.check("enable 2 adds what enable 1 added", added == first_added,
                         difference(first_enabled, enabled))
        else:
            first_added, first_enabled = added, enabled
        errors = []
        addon_utils.disable("sunlit", default_set=True, handle_error=errors.append)
        checks.check("disable %d: no error" % attempt, not errors, errors)
        left = difference(before, registry())
        checks.check("disable %d: nothing left in the registry" % attempt, not left, left)
        checks.check("disable %d: not in the preferences" % attempt,
                     "sunlit" not in bpy.context.preferences.addons.keys())


def child_env(folder):
    """A user configuration of its own for a child Blender; the library is
    the add-on's own (no SUNLIT_LIBRARY)."""
    env = dict(os.environ)
    env.pop("SUNLIT_LIBRARY", None)
    env["BLENDER_USER_CONFIG"] = os.path.join(folder, "config")
    env["BLENDER_USER_SCRIPTS"] = os.path.join(folder, "scripts")
    env["BLENDER_USER_EXTENSIONS"] = os.path.join(folder, "extensions")
    return env


def run_child(checks, what, argv, env):
    process = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=120,
                             stdin=subprocess.DEVNULL)
    output = process.stdout + process.stderr
    ok = process.returncode == 0 and "CHILD OK" in output
    if not ok:
        print("---- %s (exit %d):\n%s\n----" % (what, process.returncode, output[-3000:]))
    checks.check(what, ok, "exit %d" % process.returncode)
    return output


def case_zip(checks, folder):
    installer = install_module()
    version = installer.addon_version(SOURCE)
    archive = os.path.join(ROOT, "build", "sunlit-addon-%s.zip" % version)
    if not checks.check("build.sh wrote the zip", os.path.isfile(archive), archive):
        return
    env = child_env(folder)
    script = os.path.abspath(__file__)
    run_child(checks, "the zip installs through preferences.addon_install and enables",
              blender_probe.blender_argv(script=script, args=["child-install", archive, folder]),
              env)
    run_child(checks, "... and is enabled when Blender starts with those preferences",
              blender_probe.blender_argv(script=script, factory=False,
                                         args=["child-enabled", os.path.join(
                                             folder, "scripts", "addons", "sunlit")]), env)
    from sunlit import compat

    if compat.has_extensions():
        run_child(checks, "4.2+: the zip installs as an extension (blender_manifest.toml)",
                  blender_probe.blender_argv(script=script,
                                             args=["child-extension", archive, folder]),
                  child_env(os.path.join(folder, "as-extension")))


def child_install(checks, archive, folder):
    result = bpy.ops.preferences.addon_install(filepath=archive)
    installed = os.path.join(folder, "scripts", "addons", "sunlit")
    checks.check("addon_install finished", result == {"FINISHED"}, result)
    checks.check("into the temporary user scripts",
                 os.path.isfile(os.path.join(installed, "__init__.py")), installed)
    checks.check("with the library", os.path.isfile(os.path.join(installed, "lib",
                                                                 "libsunlit.so")))
    checks.check("with the manifest", os.path.isfile(os.path.join(installed,
                                                                  "blender_manifest.toml")))
    checks.check("no byte code in it", not any("__pycache__" in d for d, _, _ in
                                               os.walk(installed)))
    module = addon_utils.enable("sunlit", default_set=True)
    checks.check("enables from there", module is not None
                 and os.path.realpath(module.__file__).startswith(os.path.realpath(installed)),
                 module and module.__file__)
    from sunlit import native

    checks.check("loads the library it carries", os.path.realpath(native._library_path())
                 == os.path.realpath(os.path.join(installed, "lib", "libsunlit.so")),
                 native._library_path())
    checks.check("the library answers", native.version().count(".") == 2, native.version())
    checks.check("its operators are there", set(OPERATORS) <= set(dir(bpy.ops.sunlit)))
    bpy.ops.wm.save_userpref()


def child_enabled(checks, installed):
    checks.check("sunlit is enabled in the saved preferences",
                 "sunlit" in bpy.context.preferences.addons.keys(),
                 sorted(bpy.context.preferences.addons.keys()))
    module = sys.modules.get("sunlit")
    checks.check("... loaded from the installed copy", module is not None
                 and os.path.realpath(module.__file__).startswith(os.path.realpath(installed)),
                 module and module.__file__)
    checks.check("... with its operators", set(OPERATORS) <= set(dir(bpy.ops.sunlit)))


def child_extension(checks, archive, folder):
    result = bpy.ops.extensions.package_install_files(filepath=archive, repo="user_default",
                                                      enable_on_install=True)
    checks.check("package_install_files finished", result == {"FINISHED"}, result)
    name = "bl_ext.user_default.sunlit"
    checks.check("enabled as %s" % name, name in bpy.context.preferences.addons.keys(),
                 sorted(bpy.context.preferences.addons.keys()))
    module = sys.modules.get(name)
    checks.check("... with its library", module is not None and os.path.isfile(
        os.path.join(os.path.dirname(module.__file__), "lib", "libsunlit.so")))
    checks.check("... and its operators", set(OPERATORS) <= set(dir(bpy.ops.sunlit)))


def case_installed_copy(checks):
    """What build.sh installed for this Blender (run.py runs after it)."""
    installer = install_module()
    addons = bpy.utils.user_resource("SCRIPTS", path="addons")
    if "BLENDER_USER_SCRIPTS" in os.environ:
        checks.check("installed copy: not checked under a BLENDER_USER_SCRIPTS of its own", True)
        return
    installed = os.path.join(addons, "sunlit")
    if not checks.check("build.sh installed the add-on for this Blender",
                        os.path.isdir(installed), installed):
        return
    stale = [relative for path, relative in installer._files(SOURCE)
             if not os.path.isfile(os.path.join(installed, relative))
             or not filecmp.cmp(path, os.path.join(installed, relative), shallow=False)]
    checks.check("the installed copy is the source's, file for file", not stale, stale)
    library = os.path.join(ROOT, "build", "libsunlit.so")
    checks.check("... and carries build/libsunlit.so", os.path.isfile(library) and filecmp.cmp(
        library, os.path.join(installed, "lib", "libsunlit.so"), shallow=False))
    checks.check("... as a copy, not a link", not os.path.islink(installed))
    env = dict(os.environ)
    env.pop("SUNLIT_LIBRARY", None)
    run_child(checks, "... enabled in this user's preferences",
              blender_probe.blender_argv(script=os.path.abspath(__file__), factory=False,
                                         args=["child-enabled", installed]), env)


def main(checks):
    args = blender_probe.script_args()
    if args and args[0] == "child-install":
        child_install(checks, args[1], args[2])
    elif args and args[0] == "child-enabled":
        child_enabled(checks, args[1])
    elif args and args[0] == "child-extension":
        child_extension(checks, args[1], args[2])
    else:
        case_enable_disable_twice(checks)
        with tempfile.TemporaryDirectory() as folder:
            case_zip(checks, folder)
        case_installed_copy(checks)
        return
    if not checks.failed():
        print("CHILD OK")


blender_probe.run(main, "install")
