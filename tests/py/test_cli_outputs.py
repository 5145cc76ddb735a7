"""Commands that write files: an output that is an input or another output
is refused before any work (same path, another spelling, a symbolic or a
hard link), and a command with several outputs writes all of them or none,
never damaging a file already there."""

import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

CLI = os.environ.get("SUNLIT_CLI") or os.path.join(
    os.path.dirname(__file__), "..", "..", "build", "sunlit")


def run(*args, cwd=None):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


@pytest.fixture
def folder(tmp_path):
    """A 256 x 128 sky of 1 with a 2 x 2 sun of 1e5, as in.exr."""
    rgb = np.ones((128, 256, 3), np.float32)
    rgb[42:44, 60:62] = 1e5
    native.Image.from_array(rgb).write_exr(tmp_path / "in.exr")
    return tmp_path


def snapshot(folder):
    return {name: (folder / name).read_bytes() for name in sorted(os.listdir(folder))
            if (folder / name).is_file()}


def test_residual_over_the_input_is_refused(folder):
    before = snapshot(folder)
    result = run("extract", "in.exr", "--residual", "in.exr", "--lights", "l.json",
                 cwd=folder)
    assert result.returncode == 2
    assert "--residual in.exr is the input" in result.stderr
    assert snapshot(folder) == before  # the input intact, nothing written


@pytest.mark.parametrize("spelling", ["./in.exr", "sub/../in.exr", "{folder}/in.exr"])
def test_another_spelling_of_the_input_is_refused(folder, spelling):
    (folder / "sub").mkdir()
    before = snapshot(folder)
    result = run("extract", "in.exr", "--residual", spelling.format(folder=folder),
                 "--lights", "l.json", cwd=folder)
    assert result.returncode == 2, result.stderr
    assert snapshot(folder) == before


@pytest.mark.parametrize("kind", ["symbolic", "hard"])
def test_a_link_to_the_input_is_refused(folder, kind):
    if kind == "symbolic":
        os.symlink("in.exr", folder / "link.exr")  # relative to its folder
    else:
        os.link(folder / "in.exr", folder / "link.exr")
    before = snapshot(folder)
    result = run("extract", "in.exr", "--residual", "link.exr", "--lights", "l.json",
                 cwd=folder)
    assert result.returncode == 2
    assert "is the input" in result.stderr
    assert snapshot(folder) == before


def test_two_outputs_on_one_file_are_refused(folder):
    result = run("extract", "in.exr", "--residual", "x.exr", "--lights", "x.exr", cwd=folder)
    assert result.returncode == 2
    assert "same file" in result.stderr
    assert not (folder / "x.exr").exists()
    result = run("extract", "in.exr", "--residual", "r.exr", "--lights", "l.json",
                 "--overlay", "./r.exr", cwd=folder)
    assert result.returncode == 2
    assert not (folder / "r.exr").exists()


def test_failing_lights_leaves_no_residual(folder):
    # A lights name no file system takes: today the residual is written
    # first and stays.
    lights = "l" * 300 + ".json"
    result = run("extract", "in.exr", "--residual", "r.exr", "--lights", lights, cwd=folder)
    assert result.returncode != 0
    assert sorted(os.listdir(folder)) == ["in.exr"]


def test_residual_not_named_exr_is_a_usage_error(folder):
    # OpenImageIO picks the format by the name: r.png would be an 8-bit
    # picture of an HDR map.
    before = snapshot(folder)
    for name in ("r.png", "r.unknown-format", "r.hdr"):
        result = run("extract", "in.exr", "--residual", name, "--lights", "l.json", cwd=folder)
        assert result.returncode == 2, result.stderr
        assert "--residual " + name in result.stderr and ".exr" in result.stderr
        assert snapshot(folder) == before
    result = run("sky", "--sun-elevation", "30", "--sun-azimuth", "180", "-o", "s.png",
                 cwd=folder)
    assert result.returncode == 2 and snapshot(folder) == before


def test_failing_residual_leaves_no_overlay_and_keeps_old_files(folder):
    # The overlay is written before the residual, which cannot be created in
    # /proc (a folder that exists, where no file can be made).
    (folder / "o.png").write_bytes(b"old overlay")
    (folder / "l.json").write_text("old lights")
    before = snapshot(folder)
    result = run("extract", "in.exr", "--residual", "/proc/sunlit-r.exr", "--lights", "l.json",
                 "--overlay", "o.png", cwd=folder)
    assert result.returncode == 1
    assert result.stderr.startswith("sunlit extract: /proc/sunlit-r.exr: ")
    assert snapshot(folder) == before  # nothing new, nothing damaged, no temporaries


def test_failing_overlay_leaves_nothing(folder):
    (folder / "r.exr").write_bytes(b"old residual")
    before = snapshot(folder)
    result = run("extract", "in.exr", "--residual", "r.exr", "--lights", "l.json",
                 "--overlay", "o.unknown-format", cwd=folder)
    assert result.returncode == 1
    assert snapshot(folder) == before


def test_success_replaces_every_output_and_leaves_no_temporary(folder):
    for name in ("r.exr", "l.json", "o.png"):
        (folder / name).write_bytes(b"old")
    result = run("extract", "in.exr", "--residual", "r.exr", "--lights", "l.json",
                 "--overlay", "o.png", cwd=folder)
    assert result.returncode == 0, result.stderr
    assert sorted(os.listdir(folder)) == ["in.exr", "l.json", "o.png", "r.exr"]
    assert native.Image.load(folder / "r.exr").width == 256
    assert (folder / "l.json").read_text().startswith("{")
    assert (folder / "o.png").read_bytes()[:4] == b"\x89PNG"


def test_output_folder_that_does_not_exist_fails_before_any_work(folder):
    result = run("extract", "in.exr", "--residual", "r.exr", "--lights", "no/l.json",
                 cwd=folder)
    assert result.returncode == 1
    assert "no/l.json" in result.stderr
    assert sorted(os.listdir(folder)) == ["in.exr"]
    result = run("sky", "--sun-elevation", "30", "--sun-azimuth", "180", "-o", "no/sky.exr",
                 cwd=folder)
    assert result.returncode == 1 and "no/sky.exr" in result.stderr


def test_brdf_output_over_its_input_is_refused(folder):
    assert run("brdf", "bake", "lambert", "-o", "b.ddr", cwd=folder).returncode == 0
    before = snapshot(folder)
    for sub in ("convert", "plot"):
        result = run("brdf", sub, "b.ddr", "-o", "./b.ddr", cwd=folder)
        assert result.returncode == 2, (sub, result.stderr)
        assert "is the input" in result.stderr
    assert snapshot(folder) == before


def test_correct_refuses_an_output_over_its_input(folder):
    before = snapshot(folder)
    for args in (["--residual", "./in.exr"], ["--lights", "in.exr"],
                 ["--lights", "x", "--residual", "x"]):
        result = run("correct", "in.exr", "--compensate", *args, cwd=folder)
        assert result.returncode == 2, (args, result.stderr)
        assert snapshot(folder) == before


def test_correct_writes_lights_and_residual_or_neither(folder):
    (folder / "l.json").write_text("old lights")
    before = snapshot(folder)
    # The residual cannot be created (in /proc): the lights, written first,
    # must not stay.
    result = run("correct", "in.exr", "--compensate", "--lights", "l.json",
                 "--residual", "/proc/sunlit-r.exr", cwd=folder)
    assert result.returncode == 1
    assert result.stderr.startswith("sunlit correct: /proc/sunlit-r.exr: ")
    assert snapshot(folder) == before
    result = run("correct", "in.exr", "--compensate", "--residual", "r.png", cwd=folder)
    assert result.returncode == 2 and snapshot(folder) == before
    result = run("correct", "in.exr", "--compensate", "--lights", "l.json",
                 "--residual", "r.exr", cwd=folder)
    assert result.returncode == 0, result.stderr
    assert sorted(os.listdir(folder)) == ["in.exr", "l.json", "r.exr"]
    assert (folder / "l.json").read_text().startswith("{")


def test_a_long_image_name_is_refused_before_the_work_or_written(folder):
    """An image output is staged as name.part<pid>.exr and the library
    writes name.part<pid>.tmp<pid>.exr beside it: a name the check let
    through made that temporary longer than NAME_MAX, and the write failed
    after the work, naming the temporary. Now the longest name allowed is
    written and one byte more is a usage error."""
    longest = os.pathconf(folder, "PC_NAME_MAX") - 23   # ".part" ".tmp", 2 pids
    fits = "r" * (longest - 4) + ".exr"
    result = run("extract", "in.exr", "--residual", fits, "--lights", "l.json", cwd=folder)
    assert result.returncode == 0, result.stderr
    assert sorted(os.listdir(folder)) == sorted(["in.exr", fits, "l.json"])
    os.remove(folder / fits)
    os.remove(folder / "l.json")
    before = snapshot(folder)
    too_long = "r" + fits
    result = run("extract", "in.exr", "--residual", too_long, "--lights", "l.json",
                 cwd=folder)
    assert result.returncode == 2, result.stderr
    assert "too long" in result.stderr and ".tmp" not in result.stderr
    assert snapshot(folder) == before


@pytest.fixture
def full_disk(tmp_path):
    """A 256 kB tmpfs filled to its last block, holding old.exr and old.png
    of known bytes; the test is skipped where it cannot be mounted (not
    root, or no mount in the container), saying why."""
    if os.geteuid() != 0:
        pytest.skip("a full disk needs a tmpfs, and mounting one needs root")
    mount_point = tmp_path / "full"
    mount_point.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mount_point)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip("mount -t tmpfs failed: %s" % done.stderr.strip())
    try:
        (mount_point / "old.exr").write_bytes(b"known exr bytes")
        (mount_point / "old.png").write_bytes(b"known png bytes")
        with open(mount_point / "filler", "wb", buffering=0) as filler:
            try:
                while True:  # unbuffered: nothing is left to fail at close
                    filler.write(b"\0" * 512)
            except OSError:
                pass
        yield mount_point
    finally:
        subprocess.run(["umount", str(mount_point)], check=False)


def test_an_exr_written_on_a_full_disk_fails_and_keeps_the_old_file(full_disk):
    # OpenImageIO's OpenEXR writer reports no error when the disk is full;
    # the library reads the temporary back before renaming it over the file.
    # A flat map compresses to a few kB: the writer's buffered bytes fail
    # at close, the case OpenImageIO does not report (noise would fail
    # earlier, in write_image, which it does report).
    image = native.Image.from_array(np.full((128, 256, 3), 0.5, np.float32))
    with pytest.raises(native.SunlitError, match="old.exr: write failed.*unchanged"):
        image.write_exr(full_disk / "old.exr")
    assert (full_disk / "old.exr").read_bytes() == b"known exr bytes"
    assert sorted(os.listdir(full_disk)) == ["filler", "old.exr", "old.png"]


def test_cli_outputs_on_a_full_disk_fail_and_keep_the_old_files(folder, full_disk):
    done = run("extract", folder / "in.exr", "--residual", full_disk / "old.exr",
               "--lights", folder / "lights.json")
    assert done.returncode != 0
    assert "old.exr" in done.stderr
    assert (full_disk / "old.exr").read_bytes() == b"known exr bytes"
    done = run("sky", "--sun-elevation", "30", "--sun-azimuth", "180", "--sun",
               "--width", "256", "--output", full_disk / "old.exr")
    assert done.returncode != 0, done.stderr
    assert (full_disk / "old.exr").read_bytes() == b"known exr bytes"
    assert sorted(os.listdir(full_disk)) == ["filler", "old.exr", "old.png"]
