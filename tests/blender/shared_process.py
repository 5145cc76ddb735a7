"""Run many Blender test scripts in one Blender process, one after another,
each on Blender's factory settings: tests/blender/run.py starts it once per
lane for the scripts that do not ask for a process of their own (a script
that sets OWN_PROCESS = "why" at module level keeps one). Not a test itself.

    blender -b --factory-startup --python-exit-code 1 -P this -- RESULTS LOGDIR SCRIPT...
    VENV/bin/python this RESULTS LOGDIR SCRIPT...

Why: starting Blender (or importing bpy) and loading the add-on and its
library cost seconds per script and lane; the scripts' checks are the same
either way.

Each script sees what its own process would give it: the factory settings
(bpy.ops.wm.read_factory_settings, the default scene of --factory-startup),
sys.argv as its own command line would set it (under the executable: the
executable, its options and -P script; under the module: the script), run as __main__ with its own
__file__. Around each script this process saves and puts back os.environ,
sys.path and the working directory, unregisters the add-on if the script
left it registered, and forgets every module imported from the checkout
(the add-on, the test helpers, bench/blender), so the next script imports
them afresh.

A script passes when it returns or calls sys.exit(0) (or sys.exit(None))
and fails on any other exit code or an exception that escapes it, as with
--python-exit-code 1. Its stdout and stderr (file descriptors 1 and 2: also
what Blender and the library's C code print) go to LOGDIR/<script>.log.

RESULTS gets one JSON line as each script starts ({"start": script}) and one
as it ends ({"script", "status", "seconds", "cpu_seconds"}: its wall time, and
the processor time of this process and of the children the script waited
for); run.py reads them as they come,
so that it can stop a script that runs past its timeout, or say which script
took the process down if it died, and start a new process for the rest."""

import json
import os
import resource
import runpy
import sys
import time
import traceback

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
CHECKOUT = os.path.realpath(os.path.join(HERE, "..", ".."))


def is_module():
    """True under the bpy module (PyPI's Blender: no Blender executable)."""
    return not bpy.app.binary_path


def checkout_modules(kept):
    """Names of the imported modules that live in the checkout, but for
    those in `kept` (this runner itself: Blender's -P makes it __main__)."""
    names = []
    for name, module in list(sys.modules.items()):
        path = getattr(module, "__file__", None)
        if name not in kept and path and os.path.realpath(path).startswith(CHECKOUT + os.sep):
            names.append(name)
    return names


def unregister_addon():
    """The add-on unregistered if a script left it registered (a failed
    check before its sunlit.unregister(), say), by addon_utils or by
    sunlit.register() directly."""
    try:
        import addon_utils
        if "sunlit" in bpy.context.preferences.addons:
            addon_utils.disable("sunlit", default_set=False)
    except Exception:
        traceback.print_exc()
    sunlit = sys.modules.get("sunlit")
    if sunlit is not None and hasattr(bpy.types.Scene, "sunlit"):
        try:
            sunlit.unregister()
        except Exception:
            traceback.print_exc()


def restore_environ(saved):
    """os.environ as `saved`: only what a script changed is set again."""
    for name in [n for n in os.environ if n not in saved]:
        del os.environ[name]
    for name, value in saved.items():
        if os.environ.get(name) != value:
            os.environ[name] = value


def run_script(script, argv):
    """'passed' or 'failed (...)': the script run as __main__."""
    sys.argv = list(argv)
    try:
        runpy.run_path(script, run_name="__main__")
    except SystemExit as done:
        code = done.code
        if code is None or code == 0:
            return "passed"
        return "failed (exit %s)" % (code if isinstance(code, int) else 1)
    except BaseException:  # noqa: B902 - a test's crash is its failure
        traceback.print_exc()
        return "failed (exception)"
    return "passed"


def cpu_seconds():
    """User and system time of this process (every thread: Cycles' and the
    library's) and of its children that have been waited for."""
    return sum(r.ru_utime + r.ru_stime for r in (resource.getrusage(resource.RUSAGE_SELF),
                                                  resource.getrusage(resource.RUSAGE_CHILDREN)))


def main(argv):
    results_path, logs = argv[0], argv[1]
    scripts = argv[2:]
    os.makedirs(logs, exist_ok=True)
    prefix = [] if is_module() else [sys.argv[0], "-b", "--factory-startup",
                                     "--python-exit-code", "1", "-P"]
    saved_environ, saved_path, saved_cwd = dict(os.environ), list(sys.path), os.getcwd()
    kept = set(sys.modules)
    saved_stdout, saved_stderr = os.dup(1), os.dup(2)
    with open(results_path, "a") as results:
        for script in scripts:
            name = os.path.basename(script)
            results.write(json.dumps({"start": name}) + "\n")
            results.flush()
            start, cpu_start = time.monotonic(), cpu_seconds()
            with open(os.path.join(logs, name + ".log"), "w") as log:
                sys.stdout.flush()
                sys.stderr.flush()
                os.dup2(log.fileno(), 1)
                os.dup2(log.fileno(), 2)
                try:
                    bpy.ops.wm.read_factory_settings()
                    print("(run in a shared %s process: tests/blender/shared_process.py)"
                          % ("bpy module" if is_module() else "Blender"), flush=True)
                    status = run_script(script, prefix + [script])
                finally:
                    unregister_addon()
                    for module in checkout_modules(kept):
                        sys.modules.pop(module, None)
                    restore_environ(saved_environ)
                    sys.path[:] = saved_path
                    os.chdir(saved_cwd)
                    sys.stdout.flush()
                    sys.stderr.flush()
                    os.dup2(saved_stdout, 1)
                    os.dup2(saved_stderr, 2)
            seconds, cpu = time.monotonic() - start, cpu_seconds() - cpu_start
            results.write(json.dumps({"script": name, "status": status,
                                      "seconds": round(seconds, 2),
                                      "cpu_seconds": round(cpu, 2)}) + "\n")
            results.flush()


if __name__ == "__main__":
    arguments = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    main(arguments)
