"""The farm's planning and merge without Blender (addon/sunlit/farm):
tiles cover the image exactly for odd sizes and N = 1, 2, 3, 4, 7, 16;
their border fractions truncate to the tiles' pixel edges in Blender's
single precision and in double (the engine's border_rect); the task list
of stills, animations and tiled animations; the merge puts each tile's
rectangle in place, writes an EXR and a PNG, and refuses missing,
mis-sized and truncated tiles, naming them."""

import os
import subprocess
import sys

import numpy as np
import pytest

ADDON = os.path.join(os.path.dirname(__file__), "..", "..", "addon")
sys.path.insert(0, ADDON)
from sunlit.farm import merge, plan  # noqa: E402

COUNTS = (1, 2, 3, 4, 7, 16)
SIZES = ((32, 24), (33, 17), (1921, 1081), (17, 33), (7, 16), (16, 7), (4097, 3))


def coverage(width, height, rects):
    hits = np.zeros((height, width), np.int32)
    for x0, y0, x1, y1 in rects:
        assert all(isinstance(v, int) for v in (x0, y0, x1, y1))
        assert 0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height
        hits[y0:y1, x0:x1] += 1
    return hits


@pytest.mark.parametrize("count", COUNTS)
@pytest.mark.parametrize("width,height", SIZES)
def test_tiles_cover_the_image_exactly(width, height, count):
    try:
        rects = plan.tiles(width, height, count)
    except plan.PlanError:
        columns, rows = plan.grid(count)
        assert min(columns, rows) > min(width, height) or max(columns, rows) > max(width,
                                                                                    height)
        return
    assert len(rects) == count
    assert (coverage(width, height, rects) == 1).all()  # no gap, no overlap


@pytest.mark.parametrize("count", COUNTS)
@pytest.mark.parametrize("width,height", SIZES)
def test_border_fractions_round_to_the_edges(width, height, count):
    try:
        rects = plan.tiles(width, height, count)
    except plan.PlanError:
        return
    for rect in rects:
        fractions = plan.border(rect, width, height)
        if fractions is None:
            assert rect == (0, 0, width, height)
            continue
        x0, y0, x1, y1 = rect
        wanted = (x0, height - y1, x1, height - y0)  # Blender's: from the bottom
        sizes = (width, height, width, height)
        for fraction, edge, size in zip(fractions, wanted, sizes):
            assert 0.0 <= fraction <= 1.0
            assert fraction == float(np.float32(fraction))  # what Blender stores
            assert plan.blender_edge(fraction, size) == edge  # single precision
            assert int(fraction * size) == edge  # the engine's export.border_rect


def test_every_edge_of_large_images():
    for size in (1, 2, 3, 255, 1000, 4096, 16384, 65535):
        for edge in range(0, size + 1, max(1, size // 997)):
            f = plan.border_fraction(edge, size)
            assert plan.blender_edge(f, size) == edge and int(f * size) == edge


def test_grid():
    assert [plan.grid(n) for n in COUNTS] == [(1, 1), (2, 1), (3, 1), (2, 2), (7, 1), (4, 4)]
    with pytest.raises(plan.PlanError):
        plan.grid(0)
    with pytest.raises(plan.PlanError):
        plan.tiles(3, 3, 4 * 4 * 4)


def test_tasks(tmp_path):
    still = plan.describe("scene.blend", tmp_path, 32, 24, tiles_count=4, samples=8)
    tasks = plan.tasks(still)
    assert [t["tile"] for t in tasks] == [0, 1, 2, 3] and {t["frame"] for t in tasks} == {1}
    assert len({t["output"] for t in tasks}) == 4
    assert all(t["output"].startswith(str(tmp_path)) for t in tasks)
    assert plan.merges(still)[0][2] == os.path.join(str(tmp_path), "scene.exr")
    animation = plan.describe("scene.blend", tmp_path, 32, 24, frames=(1, 3))
    assert [os.path.basename(t["output"]) for t in plan.tasks(animation)] == [
        "scene_0001.exr", "scene_0002.exr", "scene_0003.exr"]
    assert all(t["border"] is None for t in plan.tasks(animation))
    assert plan.merges(animation) == []
    both = plan.describe("scene.blend", tmp_path, 32, 24, frames=(5, 6), tiles_count=3)
    assert len(plan.tasks(both)) == 6
    assert [m[2] for m in plan.merges(both)] == [
        os.path.join(str(tmp_path), "scene_0005.exr"), os.path.join(str(tmp_path),
                                                                     "scene_0006.exr")]
    with pytest.raises(plan.PlanError, match="Noise Threshold"):
        plan.describe("scene.blend", tmp_path, 32, 24, tiles_count=2, noise_threshold=0.01)
    with pytest.raises(plan.PlanError, match="Time Limit"):
        plan.describe("scene.blend", tmp_path, 32, 24, tiles_count=2, time_limit_s=5.0)
    assert plan.describe("scene.blend", tmp_path, 32, 24, frames=(1, 2), time_limit_s=5.0)
    plan.write(both)
    assert plan.read(tmp_path) == both


try:
    import OpenImageIO  # noqa: F401  (the test's own images; the farm needs none)
except ImportError:
    OpenImageIO = None
needs_oiio = pytest.mark.skipif(OpenImageIO is None, reason="python3-openimageio is not installed")
CLI = os.environ.get("SUNLIT_CLI") or os.path.join(os.path.dirname(__file__), "..", "..",
                                                   "build", "sunlit")
needs_cli = pytest.mark.skipif(not os.path.isfile(CLI), reason="the sunlit CLI is not built")


@pytest.fixture
def cli(monkeypatch):
    """The merge runs the sunlit program of the build tree (SUNLIT_CLI)."""
    monkeypatch.setenv("SUNLIT_CLI", os.path.abspath(CLI))
    return os.path.abspath(CLI)


def write_image(path, pixels, names=("R", "G", "B", "A"), kind="float"):
    """An image file written with OpenImageIO's Python module (the test's
    tool only)."""
    height, width, channels = pixels.shape
    spec = OpenImageIO.ImageSpec(width, height, channels, kind)
    spec.channelnames = tuple(names)
    out = OpenImageIO.ImageOutput.create(str(path))
    assert out.open(str(path), spec)
    assert out.write_image(np.ascontiguousarray(pixels))
    assert out.close()


def read_image(path):
    source = OpenImageIO.ImageInput.open(str(path))
    assert source is not None, OpenImageIO.geterror()
    spec = source.spec()
    pixels = source.read_image(0, 0, 0, spec.nchannels, "float")
    source.close()
    return (np.asarray(pixels, np.float32).reshape(spec.height, spec.width, spec.nchannels),
            list(spec.channelnames))


def paeth(a, b, c):
    """PNG's Paeth predictor (ISO/IEC 15948, 9.4)."""
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else b if pb <= pc else c


def png_bytes(path):
    """The 8-bit samples of a non-interlaced PNG (ISO/IEC 15948, sections
    11.2.2 IHDR, 9 filters), decoded with zlib: what the file holds, with no
    colour handling by a reader in between."""
    import struct
    import zlib
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    at, chunks = 8, {}
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        chunks.setdefault(kind, b"")
        chunks[kind] += data[at + 8:at + 8 + length]
        at += 12 + length
    width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", chunks[b"IHDR"])
    assert depth == 8 and interlace == 0
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    raw, stride = zlib.decompress(chunks[b"IDAT"]), width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        row = raw[y * (stride + 1):(y + 1) * (stride + 1)]
        kind, line = row[0], bytearray(row[1:])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            line[i] = (line[i] + (0, a, b, (a + b) // 2, paeth(a, b, c))[kind]) & 0xFF
        rows.append(bytes(line))
        previous = line
    return np.frombuffer(b"".join(rows), np.uint8).reshape(height, width, channels)


def srgb8(pixels):
    """The PNG the merge must write: linear RGB(A) to sRGB-encoded 8 bits
    (IEC 61966-2-1), NaN as 0, clipped to 0..1, alpha linear, in single
    precision."""
    out = np.clip(np.nan_to_num(pixels, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    rgb = out[..., :3]
    out[..., :3] = np.where(rgb <= 0.0031308, rgb * 12.92,
                            1.055 * np.power(rgb, 1.0 / 2.4) - 0.055)
    return np.round(out * 255.0).astype(np.uint8)


def tiled_job(tmp_path, width=33, height=17, count=7):
    job = plan.describe("scene.blend", tmp_path, width, height, tiles_count=count)
    rng = np.random.default_rng(3)
    full = (rng.random((height, width, 4)) * 10).astype(np.float32)
    # Opaque: OpenImageIO writes a 4-channel PNG unassociated (its colours
    # divided by alpha, as PNG stores them) and reads it back associated.
    full[..., 3] = 1.0
    os.makedirs(tmp_path / "tiles")
    for task in plan.tasks(job):
        x0, y0, x1, y1 = task["rect"]
        tile = np.zeros_like(full)
        tile[y0:y1, x0:x1] = full[y0:y1, x0:x1]
        write_image(task["output"], tile)
    return job, full


def test_the_farm_imports_no_image_or_array_module():
    """Every module a node runs outside Blender, in a Python that cannot
    import numpy or OpenImageIO."""
    code = ("import sys; sys.modules.update(numpy=None, OpenImageIO=None); "
            "import sunlit.farm.worker, sunlit.farm.summary, sunlit.farm.merge, "
            "sunlit.farm.submit, sunlit.farm.local, sunlit.farm.preflight, sunlit.farm.cli; "
            "print('ok')")
    process = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=dict(os.environ, PYTHONPATH=ADDON))
    assert process.returncode == 0 and process.stdout.strip() == "ok", process.stderr


@needs_oiio
@needs_cli
def test_merge_is_exact(tmp_path, cli):
    job, full = tiled_job(tmp_path)
    [path] = merge.merge_job(job, out=open(os.devnull, "w"))
    pixels, names = read_image(path)
    assert names == ["R", "G", "B", "A"]
    np.testing.assert_array_equal(pixels, full)
    png = os.path.splitext(path)[0] + ".png"
    np.testing.assert_array_equal(png_bytes(png), srgb8(full))
    assert not [n for n in os.listdir(tmp_path) if "partial" in n]


@needs_oiio
@needs_cli
def test_merge_png_encoding_at_the_edges(tmp_path, cli):
    """0, the sRGB knee, mid grey, 1, above 1, below 0, NaN and infinities:
    the PNG's bytes as IEC 61966-2-1 gives them, alpha linear (NaN as 0:
    transparent); the EXR keeps the values as they are (NaN too)."""
    values = np.array([[[0.0, 0.0031308, 0.18, 1.0], [0.5, 2.0, -1.0, np.nan]],
                       [[np.inf, -np.inf, 1e-30, 1.0], [np.nan, 0.04, 3e38, 0.0]]], np.float32)
    job = plan.describe("scene.blend", tmp_path, 2, 2, tiles_count=2)
    os.makedirs(tmp_path / "tiles")
    for task in plan.tasks(job):
        x0, y0, x1, y1 = task["rect"]
        tile = np.zeros_like(values)
        tile[y0:y1, x0:x1] = values[y0:y1, x0:x1]
        write_image(task["output"], tile)
    [path] = merge.merge_job(job, out=open(os.devnull, "w"))
    assert png_bytes(os.path.splitext(path)[0] + ".png").tolist() == [
        [[0, 10, 118, 255], [188, 255, 0, 0]], [[255, 0, 0, 255], [0, 56, 255, 0]]]
    assert srgb8(values).tolist() == png_bytes(os.path.splitext(path)[0] + ".png").tolist()
    pixels, _ = read_image(path)
    assert np.array_equal(pixels, values, equal_nan=True)


@needs_oiio
@needs_cli
def test_merge_refuses_bad_tiles(tmp_path, cli):
    job, full = tiled_job(tmp_path)
    tasks = plan.tasks(job)
    os.unlink(tasks[2]["output"])
    write_image(tasks[4]["output"], full[:5, :5])
    with open(tasks[5]["output"], "r+b") as f:
        f.truncate(os.path.getsize(tasks[5]["output"]) // 2)
    write_image(tasks[6]["output"], full[..., :3], names=("R", "G", "B"))
    with pytest.raises(merge.MergeError) as error:
        merge.merge_job(job, out=open(os.devnull, "w"))
    text = str(error.value)
    assert text.startswith("cannot merge 4 tile(s): ")
    assert tasks[2]["output"] + ": missing" in text
    assert tasks[4]["output"] + ": 5 x 5, the job's image is 33 x 17" in text
    assert tasks[5]["output"] + ": cannot be read whole" in text
    assert (tasks[6]["output"] + ": channels ['R', 'G', 'B'], the first tile's are "
            "['R', 'G', 'B', 'A']") in text
    assert tasks[0]["output"] not in text
    assert not os.path.exists(os.path.join(str(tmp_path), "scene.exr"))
    assert not os.path.exists(os.path.join(str(tmp_path), "scene.png"))
    assert not [n for n in os.listdir(tmp_path) if "partial" in n]
    found = merge.problems([t["output"] for t in tasks], 33, 17)
    assert [bool(f) for f in found] == [False, False, True, False, True, True, False]
    assert found[2] == tasks[2]["output"] + ": missing"
    assert merge.problem(tasks[5]["output"], 33, 17)
    assert merge.problem(tasks[0]["output"], 33, 17) == ""
    empty = tmp_path / "empty.exr"
    empty.write_bytes(b"")
    assert merge.problem(str(empty), 33, 17).startswith(str(empty) + ": cannot be opened")


@needs_cli
def test_the_merge_command_refuses_bad_usage(tmp_path):
    """`sunlit farm merge` itself: exit 2 and a message for each misuse."""
    def run(*args):
        process = subprocess.run([CLI, "farm", "merge"] + list(args), capture_output=True,
                                 text=True)
        return process.returncode, process.stderr
    tile = str(tmp_path / "t.exr")
    for args, text in ((["--check", tile], "--size WxH is required"),
                       (["--size", "0x4", "--check", tile], "--size takes WxH"),
                       (["--size", "4x-1", "--check", tile], "--size takes WxH"),
                       (["--size", "4x4x", "--check", tile], "--size takes WxH"),
                       (["--size", "4x4", "--check"], "--check takes files only"),
                       (["--size", "4x4", "--out", "m.exr"], "at least one --tile"),
                       (["--size", "4x4", "--out", "m.exr", "--tile", "0", "0", "5", "4", tile],
                        "not inside the 4 x 4 image"),
                       (["--size", "4x4", "--out", "m.exr", "--tile", "2", "0", "2", "4", tile],
                        "not inside"),
                       (["--size", "4x4", "--out", "m.exr", "--tile", "0", "0", "4", tile],
                        "--tile takes X0 Y0 X1 Y1 FILE"),
                       (["--size", "4x4", "--bogus"], "unknown option --bogus")):
        status, err = run(*args)
        assert status == 2 and text in err, (args, status, err)
    status, err = run("--size", "4x4", "--out", str(tmp_path / "nowhere" / "m.exr"),
                      "--tile", "0", "0", "4", "4", tile)
    assert status == 1 and tile + ": missing" in err


@needs_oiio
@needs_cli
def test_merge_write_failure_names_the_file(tmp_path, cli):
    """A merged image that cannot be written (its folder is a file): the
    message names it, and no temporary is left."""
    job, _ = tiled_job(tmp_path, count=2)
    blocker = tmp_path / "blocker"
    blocker.write_text("a file where the folder should be")
    target = str(blocker / "scene.exr")
    with pytest.raises(merge.MergeError, match="blocker/scene.exr: cannot be written"):
        merge.merge_frame(job, plan.tasks(job), target)
    assert not [n for n in os.listdir(tmp_path) if "partial" in n]


def test_the_merge_names_a_missing_program(tmp_path, monkeypatch):
    monkeypatch.setenv("SUNLIT_CLI", str(tmp_path / "no-such-sunlit"))
    with pytest.raises(merge.MergeError, match="SUNLIT_CLI=.*no-such-sunlit is not an "
                                               "executable file"):
        merge.problem(str(tmp_path / "t.exr"), 4, 4)
    job = {"sunlit": str(tmp_path / "gone" / "sunlit"), "width": 4, "height": 4}
    with pytest.raises(merge.MergeError, match="the job's sunlit program .*gone/sunlit"):
        merge.problem(str(tmp_path / "t.exr"), 4, 4, job)


def test_analysis_file_round_trips_every_float(tmp_path):
    from sunlit.farm import analysis

    rng = np.random.default_rng(11)
    floats = list(rng.standard_normal(200) * 10.0 ** rng.integers(-300, 300, 200))
    floats += [0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1.7976931348623157e308,
               float("inf"), -float("inf"), float("nan"), 0.1, 1.0 / 3.0]
    key = ("file", "/maps/sunny.exr", 123, 1700000000123456789,
           (True, 3.5, (("fill", "mean"), ("radius_deg", 2.0000000000000004))), 30.0, 1.0)
    summary = {"scale": floats[0], "sources": [{"direction": floats[1:4], "is_sun": True}],
               "mode": "COMPENSATE", "target_ratio": None, "pixels": np.float64(floats[4]),
               "all": floats, "array": np.array(floats[:5])}
    region = np.array([5, 9, 6, 7, 1023, 1024, 2047, 0, 1025, 3 * 2 ** 40], dtype=np.int64)
    record = (key, floats[5], summary, ["a warning"], [{"flux": floats[6], "n": 7}], [region])
    records = [analysis.saved_record(record)]
    path = analysis.dump(records, str(tmp_path / "analysis.json"))
    loaded = analysis.load(path)
    assert list(loaded) == [key]
    scale, summary2, warnings, sources, regions = loaded[key]
    assert regions == [[0, 1, 5, 3, 9, 1, 1023, 3, 2047, 1, 3 * 2 ** 40, 1]]
    assert np.array_equal(analysis.pixels(regions[0]), np.sort(region))
    assert scale.hex() == floats[5].hex() and warnings == ["a warning"]
    assert [f.hex() for f in summary2["all"]] == [float(f).hex() for f in floats]
    assert summary2["pixels"].hex() == float(floats[4]).hex()
    assert isinstance(summary2["array"], list) and analysis.same(summary2["array"],
                                                                 [float(f) for f in floats[:5]])
    assert analysis.same(sources, [{"flux": float(floats[6]), "n": 7}])
    assert not analysis.same(1.0, 1.0000000000000002) and not analysis.same((1.0,), [1.0])
    assert not analysis.same(0.0, -0.0)
    assert os.listdir(tmp_path) == ["analysis.json"]


def test_region_runs_are_lossless_and_compact():
    from sunlit.farm import analysis

    rng = np.random.default_rng(5)
    # A disc of 20 pixels radius on a 1024-wide map: one run per row.
    rows, columns = np.mgrid[-20:21, -20:21]
    inside = rows ** 2 + columns ** 2 <= 400
    disc = ((rows + 100) * 1024 + (columns + 1010) % 1024)[inside]  # across the seam
    for region in (disc, rng.choice(10 ** 6, 5000, replace=False), np.array([7]),
                   np.array([], dtype=np.int64)):
        runs = analysis.runs(rng.permutation(region))
        assert all(isinstance(v, int) for v in runs)
        assert np.array_equal(analysis.pixels(runs), np.sort(region))
    # At most two runs per row (the seam splits a row), for 1257 pixels.
    assert disc.size == 1257 and len(analysis.runs(disc)) // 2 <= 2 * 41
    # A repeated index stays (the library refuses it, naming it).
    assert np.array_equal(analysis.pixels(analysis.runs([3, 3, 4])), [3, 3, 4])
    for bad in ([1], [4, 0], [4, -2]):
        with pytest.raises(ValueError):
            analysis.pixels(bad)


def test_an_analysis_file_of_another_format_is_refused(tmp_path):
    from sunlit.farm import analysis

    path = tmp_path / "analysis.json"
    path.write_text('{"format": "sunlit-farm-analysis 1", "records": []}')
    with pytest.raises(ValueError, match="prepare the job again"):
        analysis.load(str(path))
