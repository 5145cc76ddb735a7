"""The CLI on hostile inputs: headers claiming more pixels than
SUNLIT_IMAGE_MAX_PIXELS, files cut short, a folder, a FIFO and a device
where a map or a BRDF file is expected. Each run must end with exit status 1
(a file failed), one message naming the file, and nothing written: the
folder holds exactly what it held before (no output, no temporary left).

Only the CLI is run (no ctypes), so ./build.sh sanitize runs this file
against the AddressSanitizer build of the CLI as well."""

import os
import struct
import subprocess

import pytest

CLI = os.environ.get("SUNLIT_CLI") or os.path.join(
    os.path.dirname(__file__), "..", "..", "build", "sunlit")


def run(*args, cwd=None):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


def snapshot(folder):
    return {name: (folder / name).read_bytes() if (folder / name).is_file() else None
            for name in sorted(os.listdir(folder))}


def exr_header(data_w, data_h, display_w, display_h):
    """A scanline, uncompressed, half RGB OpenEXR header with the given
    windows and a complete offset table pointing past the end (no pixels)."""
    def attribute(name, kind, value):
        return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value
    channels = b"".join(c + b"\0" + struct.pack("<iBBBBii", 1, 0, 0, 0, 0, 1, 1)
                        for c in (b"B", b"G", b"R")) + b"\0"
    head = b"\x76\x2f\x31\x01" + struct.pack("<i", 2)
    head += attribute("channels", "chlist", channels)
    head += attribute("compression", "compression", b"\0")
    head += attribute("dataWindow", "box2i", struct.pack("<iiii", 0, 0, data_w - 1, data_h - 1))
    head += attribute("displayWindow", "box2i",
                      struct.pack("<iiii", 0, 0, display_w - 1, display_h - 1))
    head += attribute("lineOrder", "lineOrder", b"\0")
    head += attribute("pixelAspectRatio", "float", struct.pack("<f", 1.0))
    head += attribute("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0))
    head += attribute("screenWindowWidth", "float", struct.pack("<f", 1.0))
    head += b"\0"
    past_end = len(head) + 8 * data_h + 1000
    return head + b"".join(struct.pack("<Q", past_end + i) for i in range(data_h))


@pytest.fixture
def folder(tmp_path):
    return tmp_path


def hostile_maps(folder):
    """name -> (path, text the message must hold)."""
    maps = {}
    (folder / "huge.exr").write_bytes(exr_header(100000, 50000, 100000, 50000))
    maps["huge.exr"] = ("huge.exr", "larger than")
    (folder / "huge_display.exr").write_bytes(exr_header(1, 1, 32768, 16385))
    maps["huge_display.exr"] = ("huge_display.exr", "display window")
    (folder / "huge.hdr").write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 50000 +X 100000\n")
    maps["huge.hdr"] = ("huge.hdr", "larger than")
    flat = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8 +X 16\n" + bytes([128, 128, 128, 129]) * 60
    (folder / "cut.hdr").write_bytes(flat)
    maps["cut.hdr"] = ("cut.hdr", "truncated")
    (folder / "cut.exr").write_bytes(exr_header(64, 32, 64, 32)[:150])
    maps["cut.exr"] = ("cut.exr", None)
    (folder / "empty.exr").write_bytes(b"")
    maps["empty.exr"] = ("empty.exr", "empty")
    (folder / "folder.exr").mkdir()
    maps["folder.exr"] = ("folder.exr", "folder")
    os.mkfifo(folder / "fifo.exr")
    maps["fifo.exr"] = ("fifo.exr", "not a regular file")
    maps["missing.exr"] = ("missing.exr", "No such file")
    maps["zero"] = ("/dev/zero", "not a regular file")
    return maps


COMMANDS = {
    "analyze": lambda path: ["analyze", path],
    "extract": lambda path: ["extract", path, "--residual", "r.exr", "--lights", "l.json",
                             "--overlay", "o.png"],
    "correct": lambda path: ["correct", path, "--compensate", "--lights", "c.json"],
}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_hostile_maps_fail_naming_the_file_and_write_nothing(folder, command):
    maps = hostile_maps(folder)
    before = snapshot(folder)
    for name, (path, expected) in maps.items():
        result = run(*COMMANDS[command](path), cwd=folder)
        assert result.returncode == 1, (name, result.returncode, result.stderr)
        assert path in result.stderr, (name, result.stderr)
        if expected:
            assert expected in result.stderr, (name, result.stderr)
        assert "AddressSanitizer" not in result.stderr and "runtime error" not in result.stderr
        assert snapshot(folder) == before, name  # nothing written, nothing left


def test_hostile_brdf_files_fail_naming_the_file(folder):
    (folder / "folder.ddr").mkdir()
    os.mkfifo(folder / "fifo.ddr")
    (folder / "cut.ddr").write_text("# DDR\nSymmetry PlaneSymmetrical\nSpectralRepresentation")
    # Finite values whose kbdf factor takes them past SUNLIT_BRDF_MAX_VALUE
    # (1e100), which made NaN in the table before the limit.
    (folder / "huge.ddr").write_text(
        "Source Measured\nTypeSym PlaneSymmetrical\nTypeColorModel BW\n"
        "TypeData Luminance Absolute\nsigma 2\n 0 60\nphi 2\n 0 180\ntheta 3\n 0 90 180\n"
        "bw\n kbdf\n 1e300 2\n def\n" + " ".join(["1e10"] * 12) + "\n enddef\n")
    before = snapshot(folder)
    for name, expected in [("folder.ddr", "folder"), ("fifo.ddr", "not a regular file"),
                           ("cut.ddr", None), ("huge.ddr", "exceeds"), ("missing.ddr", "No such")]:
        result = run("brdf", "info", name, cwd=folder)
        assert result.returncode == 1, (name, result.returncode, result.stderr)
        assert name in result.stderr, (name, result.stderr)
        if expected:
            assert expected in result.stderr, (name, result.stderr)
        assert snapshot(folder) == before, name
