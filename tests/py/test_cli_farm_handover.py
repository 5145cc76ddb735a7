"""`sunlit farm ...` in the C CLI: it hands the command over to the farm's
Python tool (python3 -m sunlit.farm, addon/sunlit/farm), with the add-on
on PYTHONPATH and the library it found in SUNLIT_LIBRARY; says what it did
not find; and a refused submit comes back through it within seconds, from
a Python that has no numpy. The farm's own logic is tested without the CLI
in test_farm_slurm_commands.py and test_farm_preflight.py (marked
python_side: the sanitizer builds leave them out, these run there)."""

import os
import subprocess
import sys
import time

import pytest

from test_farm_preflight import fake, refused  # noqa: F401  (fake is a fixture)
from test_farm_slurm_commands import executable

CLI = os.environ.get("SUNLIT_CLI") or os.path.join(os.path.dirname(__file__), "..", "..",
                                                   "build", "sunlit")
LIBRARY = os.environ.get("SUNLIT_LIBRARY") or os.path.join(os.path.dirname(__file__), "..",
                                                           "..", "build", "libsunlit.so")
needs_cli = pytest.mark.skipif(not os.path.isfile(CLI), reason="the sunlit CLI is not built")
needs_build = pytest.mark.skipif(not (os.path.isfile(CLI) and os.path.isfile(LIBRARY)),
                                 reason="the sunlit CLI and library are not built")

@needs_cli
def test_sunlit_farm_hands_over_to_the_python_tool(tmp_path):
    env = dict(os.environ, SUNLIT_PYTHON=sys.executable)
    env.pop("SUNLIT_ADDON_DIR", None)
    env.pop("SUNLIT_LIBRARY", None)
    process = subprocess.run([CLI, "farm", "--help"], capture_output=True, text=True, env=env)
    assert process.returncode == 0
    for name in ("submit", "status", "cancel", "plan", "task", "finish"):
        assert "\n  %s " % name in process.stdout
    # What the tool is started with: a Python that prints it.
    probe = tmp_path / "python3"
    executable(probe, "#!/bin/sh\necho \"ARGS=$*\"\necho \"PYTHONPATH=$PYTHONPATH\"\n"
               "echo \"SUNLIT_LIBRARY=$SUNLIT_LIBRARY\"\nexit 7\n")
    env.update(SUNLIT_PYTHON=str(probe), PYTHONPATH="/elsewhere")
    process = subprocess.run([CLI, "farm", "status", "/some dir"], capture_output=True,
                             text=True, env=env)
    assert process.returncode == 7  # the tool's own status
    lines = dict(line.split("=", 1) for line in process.stdout.splitlines())
    assert lines["ARGS"] == "-m sunlit.farm status /some dir"
    addon, rest = lines["PYTHONPATH"].split(":", 1)
    assert os.path.isfile(os.path.join(addon, "sunlit", "farm", "__main__.py"))
    assert rest == "/elsewhere"
    assert os.path.basename(lines["SUNLIT_LIBRARY"]).startswith("libsunlit.so")


@needs_cli
def test_sunlit_farm_says_what_it_did_not_find(tmp_path):
    env = dict(os.environ, SUNLIT_ADDON_DIR=str(tmp_path))
    process = subprocess.run([CLI, "farm", "status", "x"], capture_output=True, text=True,
                             env=env)
    assert process.returncode == 1
    assert "farm tool (sunlit/farm/__main__.py) is not found" in process.stderr
    assert str(tmp_path) in process.stderr and "SUNLIT_ADDON_DIR" in process.stderr
    env = dict(os.environ, SUNLIT_PYTHON=str(tmp_path / "no-python"))
    env.pop("SUNLIT_ADDON_DIR", None)
    process = subprocess.run([CLI, "farm", "status", "x"], capture_output=True, text=True,
                             env=env)
    assert process.returncode == 1 and "cannot run" in process.stderr


@needs_build
def test_the_cli_hands_over_and_refuses_in_seconds(fake, tmp_path):
    """The same through `sunlit farm submit` in a Python with no numpy."""
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--without-pip", str(venv)], check=True)
    env = dict(os.environ, PATH="%s:%s" % (venv / "bin", os.environ["PATH"]))
    env.pop("SUNLIT_PYTHON", None)
    out = tmp_path / "job"
    start = time.monotonic()
    process = subprocess.run([CLI, "farm", "submit", fake.scene, "--out", str(out),
                              "--blender", str(tmp_path / "no-blender")],
                             capture_output=True, text=True, env=env)
    seconds = time.monotonic() - start
    refused(fake, out, process.returncode, process.stderr, seconds,
            "Blender: %s is not an executable file" % (tmp_path / "no-blender"))
    assert process.stderr.count("\n  - ") == 1, process.stderr
