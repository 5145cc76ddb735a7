"""The farm's planning and merge without Blender (addon/sunlit/farm):
tiles cover the image exactly for odd sizes and N = 1, 2, 3, 4, 7, 16;
their border fractions truncate to the tiles' pixel edges in Blender's
single precision and in double (the engine's border_rect); the task list
of stills, animations and tiled animations; the merge puts each tile's
rectangle in place, writes an EXR and a PNG, and refuses missing,
mis-sized and truncated tiles, naming them."""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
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
    import OpenImageIO  # noqa: F401
except ImportError:
    OpenImageIO = None
needs_oiio = pytest.mark.skipif(OpenImageIO is None, reason="python3-openimageio is not installed")


def write_tile(path, pixels):
    merge._write(str(path), pixels, ["R", "G", "B", "A"], "float")


def tiled_job(tmp_path, width=33, height=17, count=7):
    job = plan.describe("scene.blend", tmp_path, width, height, tiles_count=count)
    rng = np.random.default_rng(3)
    full = (rng.random((height, width, 4)) * 10).astype(np.float32)
    full[..., 3] = 1.0  # opaque: OpenImageIO reads a PNG's colours premultiplied
    os.makedirs(tmp_path / "tiles")
    for task in plan.tasks(job):
        x0, y0, x1, y1 = task["rect"]
        tile = np.zeros_like(full)
        tile[y0:y1, x0:x1] = full[y0:y1, x0:x1]
        write_tile(task["output"], tile)
    return job, full


@needs_oiio
def test_merge_is_exact(tmp_path):
    job, full = tiled_job(tmp_path)
    [path] = merge.merge_job(job, out=open(os.devnull, "w"))
    pixels, names = merge.read(path)
    assert names == ["R", "G", "B", "A"]
    np.testing.assert_array_equal(pixels, full)
    png, _ = merge.read(os.path.splitext(path)[0] + ".png")
    np.testing.assert_array_equal(np.round(png * 255).astype(np.uint8), merge.srgb8(full))
    assert not [n for n in os.listdir(tmp_path) if "partial" in n]


def test_srgb8():
    values = np.array([[[0.0, 0.0031308, 0.18, 1.0], [0.5, 2.0, -1.0, np.nan]]], np.float32)
    assert merge.srgb8(values).tolist() == [[[0, 10, 118, 255], [188, 255, 0, 0]]]


@needs_oiio
def test_merge_refuses_bad_tiles(tmp_path):
    job, full = tiled_job(tmp_path)
    tasks = plan.tasks(job)
    os.unlink(tasks[2]["output"])
    write_tile(tasks[4]["output"], full[:5, :5])
    with open(tasks[5]["output"], "r+b") as f:
        f.truncate(os.path.getsize(tasks[5]["output"]) // 2)
    with pytest.raises(merge.MergeError) as error:
        merge.merge_job(job, out=open(os.devnull, "w"))
    text = str(error.value)
    assert "3 tile(s)" in text
    assert tasks[2]["output"] + ": missing" in text
    assert tasks[4]["output"] + ": 5 x 5, the job's image is 33 x 17" in text
    assert tasks[5]["output"] in text
    assert tasks[0]["output"] not in text
    assert not os.path.exists(os.path.join(str(tmp_path), "scene.exr"))
    assert merge.problem(tasks[5]["output"], 33, 17)
    assert merge.problem(tasks[0]["output"], 33, 17) == ""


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
