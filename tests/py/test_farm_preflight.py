"""What `sunlit farm submit` checks before it queues anything
(addon/sunlit/farm/preflight.py, docs/farm.md "What submit does"), each
failure on its own and all of them together: Blender missing, the add-on
incomplete, the library missing, the `sunlit` program missing or without
the merge, the tasks' Python missing or unable to import the farm, the
output folder not writable or not makeable, and a folder or .blend in
/tmp or on tmpfs when the cluster has several nodes. Every failure exits
2 within seconds, names what is missing, starts no Blender, queues
nothing and leaves DIR uncreated. No Blender and no Slurm needed: fake
Slurm commands and a fake Blender that records that it ran."""

import os
import subprocess
import sys
import textwrap
import time

import pytest

ADDON = os.path.join(os.path.dirname(__file__), "..", "..", "addon")
sys.path.insert(0, ADDON)
from sunlit.farm import preflight, programs, submit  # noqa: E402
from test_farm_slurm_commands import executable  # noqa: E402  (a script made runnable)

# The farm's Python, through fake Slurm commands and a fake Blender; the C
# CLI's hand-over is test_cli_farm_handover.py's (conftest.py).
pytestmark = pytest.mark.python_side

CLI = os.environ.get("SUNLIT_CLI") or os.path.join(os.path.dirname(__file__), "..", "..",
                                                   "build", "sunlit")
LIBRARY = os.environ.get("SUNLIT_LIBRARY") or os.path.join(os.path.dirname(__file__), "..",
                                                           "..", "build", "libsunlit.so")
needs_build = pytest.mark.skipif(not (os.path.isfile(CLI) and os.path.isfile(LIBRARY)),
                                 reason="the sunlit CLI and library are not built")

FAKE = textwrap.dedent('''\
    #!/bin/sh
    # A fake {name}: records its call; sinfo lists FAKE_NODES.
    echo "{name} $*" >> "$FAKE_CALLS"
    case "{name}" in
      sinfo) for n in $FAKE_NODES; do echo "$n"; done ;;
      sbatch) echo 100 ;;
    esac
    ''')


@pytest.fixture
def fake(tmp_path, monkeypatch):
    folder = tmp_path / "bin"
    folder.mkdir()
    for name in ("sbatch", "squeue", "scancel", "scontrol", "sinfo", "blender"):
        executable(folder / name, FAKE.format(name=name))
    monkeypatch.setenv("PATH", "%s:%s" % (folder, os.environ["PATH"]))
    monkeypatch.setenv("FAKE_CALLS", str(tmp_path / "calls.txt"))
    monkeypatch.setenv("FAKE_NODES", "node1")
    monkeypatch.setenv("SUNLIT_CLI", os.path.abspath(CLI))
    monkeypatch.setenv("SUNLIT_LIBRARY", os.path.abspath(LIBRARY))
    blend = tmp_path / "scene.blend"
    blend.write_bytes(b"BLENDER-fake")

    class Fake:
        bin = folder
        scene = str(blend)
        blender = str(folder / "blender")

        def calls(self):
            path = tmp_path / "calls.txt"
            return path.read_text().splitlines() if path.exists() else []

    return Fake()


def run_submit(fake, out, *more):
    """(exit status, stderr, seconds) of submit through its command entry."""
    args = submit.submit_parser().parse_args(
        [fake.scene, "--out", str(out), "--blender", fake.blender, "--python",
         sys.executable] + list(more))
    start = time.monotonic()
    import io
    err = io.StringIO()
    status = submit.submit(args, out=io.StringIO(), err=err)
    return status, err.getvalue(), time.monotonic() - start


def refused(fake, out, status, err, seconds, *texts):
    assert status == 2, err
    for text in texts:
        assert text in err, (text, err)
    assert "what its tasks need is missing" in err
    assert not os.path.exists(str(out)), "DIR was made"
    calls = fake.calls()
    assert not [c for c in calls if c.startswith(("blender", "sbatch"))], calls
    # No Blender ran (it alone takes seconds); a generous bound for a
    # loaded machine: the checks start two small programs.
    assert seconds < 60, seconds


@needs_build
def test_everything_present_passes(fake, tmp_path):
    assert preflight.problems(fake.blender, sys.executable, str(tmp_path / "job"),
                              fake.scene, ["node1"]) == []


@needs_build
def test_blender_missing(fake, tmp_path):
    out = tmp_path / "job"
    status, err, seconds = run_submit(fake, out, "--blender", str(tmp_path / "no-blender"))
    refused(fake, out, status, err, seconds, "Blender: %s is not an executable file"
            % (tmp_path / "no-blender"))
    status, err, seconds = run_submit(fake, out, "--blender", "blender-not-on-path")
    refused(fake, out, status, err, seconds, "blender-not-on-path is not found on PATH")


@needs_build
def test_addon_incomplete(fake, tmp_path, monkeypatch):
    monkeypatch.setattr(programs, "PACKAGE", str(tmp_path / "nowhere" / "sunlit"))
    out = tmp_path / "job"
    status, err, seconds = run_submit(fake, out)
    refused(fake, out, status, err, seconds, "the add-on: ",
            os.path.join(str(tmp_path), "nowhere", "sunlit", "farm", "__main__.py"))


@needs_build
def test_library_missing(fake, tmp_path, monkeypatch):
    monkeypatch.setenv("SUNLIT_LIBRARY", str(tmp_path / "libnothing.so"))
    out = tmp_path / "job"
    status, err, seconds = run_submit(fake, out)
    refused(fake, out, status, err, seconds, "the Sunlit library: SUNLIT_LIBRARY=%s is not a "
            "file" % (tmp_path / "libnothing.so"))


@needs_build
def test_sunlit_program_missing_or_without_the_merge(fake, tmp_path, monkeypatch):
    monkeypatch.setenv("SUNLIT_CLI", str(tmp_path / "no-sunlit"))
    out = tmp_path / "job"
    status, err, seconds = run_submit(fake, out)
    refused(fake, out, status, err, seconds, "the tile merge: SUNLIT_CLI=%s is not an "
            "executable file" % (tmp_path / "no-sunlit"))
    old = tmp_path / "old-sunlit"
    executable(old, "#!/bin/sh\necho 'usage: python3 -m sunlit.farm.merge DIR' >&2\nexit 2\n")
    monkeypatch.setenv("SUNLIT_CLI", str(old))
    status, err, seconds = run_submit(fake, out)
    refused(fake, out, status, err, seconds, "%s farm merge does not answer (exit 2: usage: "
            "python3 -m sunlit.farm.merge DIR)" % old)


@needs_build
def test_tasks_python_missing_or_broken(fake, tmp_path):
    out = tmp_path / "job"
    status, err, seconds = run_submit(fake, out, "--python", str(tmp_path / "no-python"))
    refused(fake, out, status, err, seconds, "the tasks' Python: %s is not an executable file"
            % (tmp_path / "no-python"))
    broken = tmp_path / "python2"
    executable(broken, "#!/bin/sh\necho 'SyntaxError: invalid syntax' >&2\nexit 1\n")
    status, err, seconds = run_submit(fake, out, "--python", str(broken))
    refused(fake, out, status, err, seconds, "the tasks' Python: %s cannot run the farm's "
            "task" % broken, "SyntaxError")


@needs_build
def test_a_python_without_numpy_or_openimageio_passes(fake, tmp_path):
    """A venv made without pip has neither: the tasks need neither."""
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--without-pip", str(venv)], check=True)
    python = str(venv / "bin" / "python3")
    for module in ("numpy", "OpenImageIO"):
        assert subprocess.run([python, "-c", "import " + module],
                              capture_output=True).returncode != 0
    assert preflight.check_python(python) == []


@needs_build
def test_output_folder_not_writable_or_not_makeable(fake, tmp_path):
    blocker = tmp_path / "blocker"
    blocker.write_text("a file")
    out = blocker / "job"
    status, err, seconds = run_submit(fake, out)
    refused(fake, out, status, err, seconds, "the output folder: %s cannot be made (%s is not "
            "a folder)" % (out, blocker))
    status, err, seconds = run_submit(fake, blocker)
    assert status == 2 and "the output folder: %s is not a folder" % blocker in err
    if os.geteuid() != 0:  # root may write anywhere
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        status, err, seconds = run_submit(fake, locked / "job")
        refused(fake, locked / "job", status, err, seconds, "not writable by this user")


@needs_build
def test_node_local_storage_on_a_cluster_of_several_nodes(fake, tmp_path, monkeypatch):
    out = tmp_path / "job"
    assert str(tmp_path).startswith("/tmp/") or preflight.node_local(str(tmp_path))
    monkeypatch.setenv("FAKE_NODES", "node1 node2 node3")
    status, err, seconds = run_submit(fake, out)
    refused(fake, out, status, err, seconds, "the output folder: %s is " % out,
            "the cluster has 3 nodes (node1, node2, node3), which must see it at the same "
            "path: use shared storage", "the .blend: %s is " % fake.scene)


def test_node_local_paths(tmp_path):
    for path in ("/tmp", "/tmp/job", "/var/tmp/a/b", "/dev/shm/x", "/run/user/0/job"):
        assert "which every machine has its own of" in preflight.node_local(path), path
    scratch, shared = tmp_path / "scratch", tmp_path / "shared data"
    scratch.mkdir()
    shared.mkdir()
    real = os.path.realpath(str(tmp_path))
    mountinfo = tmp_path / "mountinfo"
    mountinfo.write_text(
        "22 1 8:1 / / rw,relatime shared:1 - ext4 /dev/sda1 rw\n"
        "30 22 0:25 / %s/scratch rw shared:2 - tmpfs tmpfs rw\n"
        "31 22 0:26 / %s/shared\\040data rw shared:3 - nfs4 server:/export rw\n"
        % (real, real))
    assert preflight.mount_of("/", str(mountinfo)) == ("/", "ext4")
    # The longest mount point holding the path, for a folder not made yet too.
    assert preflight.mount_of(str(scratch / "job" / "x"), str(mountinfo)) == (
        real + "/scratch", "tmpfs")
    assert preflight.mount_of(str(shared / "job"), str(mountinfo)) == (
        real + "/shared data", "nfs4")
    assert preflight.mount_of(str(tmp_path / "scratchy"), str(mountinfo)) == ("/", "ext4")
    assert preflight.mount_of(str(tmp_path), str(tmp_path / "no-such-file")) is None


@needs_build
def test_every_problem_is_reported_together(fake, tmp_path, monkeypatch):
    monkeypatch.setenv("SUNLIT_LIBRARY", str(tmp_path / "libnothing.so"))
    monkeypatch.setenv("SUNLIT_CLI", str(tmp_path / "no-sunlit"))
    monkeypatch.setenv("FAKE_NODES", "node1 node2")
    out = tmp_path / "job"
    status, err, seconds = run_submit(fake, out, "--blender", str(tmp_path / "no-blender"),
                                      "--python", str(tmp_path / "no-python"))
    refused(fake, out, status, err, seconds, "Blender: ", "the Sunlit library: ",
            "the tile merge: ", "the tasks' Python: ", "the output folder: ", "the .blend: ")
    assert err.count("\n  - ") == 6, err
