"""The renderer through the ctypes binding (addon/sunlit/native.py): scenes
from numpy arrays, renders started, polled, cancelled from another thread
and read back, and the binding's own checks of what it is handed.

Physical checks use the furnace: a Lambertian surface of albedo rho under
a uniform panorama of radiance L has radiance rho L wherever it sees the
whole panorama (a plane seen from its open side), so every pixel of it
estimates rho L; the tolerance is four standard errors from the render's
own variance pass.
"""
import gc
import os
import sys
import threading
import time

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402

ALBEDO = 0.5
SKY = 2.0


def _quad(half=1.0, z=0.0):
    """Two triangles facing +z, the square |x|, |y| <= half at height z."""
    positions = np.array([[-half, -half, z], [half, -half, z], [half, half, z],
                          [-half, half, z]], np.float32)
    indices = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
    return positions, indices


@pytest.fixture(scope="module")
def device():
    return native.Device(2)


@pytest.fixture(scope="module")
def sky_environment():
    image = native.Image.from_array(np.full((32, 64, 3), SKY, np.float32))
    return native.Environment.create(image)


def _plane_scene(device, environment, half=1.0):
    scene = native.Scene(device)
    scene.add_material(native.Material("lambert", color_rgb=(ALBEDO,) * 3))
    positions, indices = _quad(half)
    scene.add_instance(scene.add_mesh(positions, indices))
    scene.set_environment(environment)
    scene.commit()
    return scene


def _top_camera(scale=1.0):
    """Orthographic, 5 units above the origin looking down, +Y up in the
    picture: the image's top rows are the world's +y side."""
    return native.camera_params("orthographic",
                                matrix=native.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0)),
                                ortho_scale=scale)


@pytest.mark.parametrize("sampler", ["independent", "sobol"])
def test_a_small_scene_renders_the_furnace_value(device, sky_environment, sampler):
    # With Sobol the variance pass overstates the error: the tolerance
    # only grows conservative.
    scene = _plane_scene(device, sky_environment)
    render = native.Render(scene, _top_camera(1.0), width=24, height=12, samples=32,
                           sampler=sampler)
    assert render.run() == "finished"
    rgba = render.read_pass("combined")
    variance = render.read_pass("variance")
    assert rgba.shape == (12, 24, 4) and rgba.dtype == np.float32
    # Every pixel sees the plane (2 units wide under a 1-unit view).
    assert np.all(rgba[..., 3] == 1.0)
    mean = rgba[..., :3].mean()
    standard_error = np.sqrt(variance.sum()) / variance.size
    assert abs(mean - ALBEDO * SKY) < 4 * standard_error + 1e-6, (mean, standard_error)
    progress = render.progress
    assert progress["state"] == "finished" and progress["passes_done"] == 32
    assert progress["pixels"] == 24 * 12
    stats = render.stats
    assert len(stats["energy_by_depth"]) == 33
    assert stats["energy_total"] > 0 and stats["camera_rays"] >= 24 * 12 * 32
    info = scene.info
    assert info["committed"] and info["triangle_count"] == 2
    assert info["bounds_min"] == [-1.0, -1.0, 0.0]


def test_read_pass_shapes_channels_flip_and_out(device, sky_environment, tmp_path):
    scene = _plane_scene(device, sky_environment)
    # A 2-unit view of a plane that is only the square |x|, |y| <= 1 moved
    # up by 1 in y: the picture's top half is the plane, the bottom the sky.
    scene.set_instance_transform(0, [[1, 0, 0, 0], [0, 1, 0, 1], [0, 0, 1, 0],
                                     [0, 0, 0, 1]])
    scene.commit()
    assert scene.info["bounds_min"][1] == 0.0
    # A transparent film, so that alpha tells the plane from the sky.
    render = native.Render(scene, _top_camera(2.0), width=16, height=16, samples=4,
                           filter_width_px=0.01, film_transparent=1)
    render.run()
    top_first = render.read_pass("combined")
    alpha = top_first[..., 3]
    assert np.all(alpha[:8] == 1.0) and np.all(alpha[8:] == 0.0)
    flipped = render.read_pass("combined", flip=True)
    np.testing.assert_array_equal(flipped, top_first[::-1])
    assert render.read_pass("combined", channels=3).shape == (16, 16, 3)
    np.testing.assert_array_equal(render.read_pass("combined", channels=3),
                                  top_first[..., :3])
    assert render.read_pass("albedo").shape == (16, 16, 3)
    assert render.read_pass("normal").shape == (16, 16, 3)
    counts = render.read_pass("sample_count")
    assert counts.shape == (16, 16, 1) and np.all(counts == 4)
    # Into a caller's array: a padded view (a crop of a wider array) and a
    # row-reversed view are written where they are.
    wide = np.zeros((16, 20, 4), np.float32)
    out = render.read_pass("combined", out=wide[:, 2:18])
    assert np.shares_memory(out, wide)
    np.testing.assert_array_equal(wide[:, 2:18], top_first)
    assert np.all(wide[:, :2] == 0) and np.all(wide[:, 18:] == 0)
    reversed_rows = np.zeros((16, 16, 4), np.float32)
    render.read_pass("combined", out=reversed_rows[::-1])
    np.testing.assert_array_equal(reversed_rows, top_first[::-1])
    # write_exr: the pass as the file holds it (the reader drops alpha).
    render.write_exr(tmp_path / "combined.exr")
    np.testing.assert_array_equal(native.Image.load(tmp_path / "combined.exr").to_array(),
                                  top_first[..., :3])
    with pytest.raises(ValueError, match="shape"):
        render.read_pass("combined", out=np.zeros((16, 16, 3), np.float32))
    with pytest.raises(ValueError, match="float32"):
        render.read_pass("combined", out=np.zeros((16, 16, 4), np.float64))
    with pytest.raises(ValueError, match="unknown pass"):
        render.read_pass("no_such_pass")
    # The mist of a render that did not keep it: refused naming the field.
    with pytest.raises(native.SunlitError, match="params.mist"):
        render.read_pass("mist")
    # A data pass of a render that did not keep them: refused naming the field.
    with pytest.raises(native.SunlitError, match="data_passes"):
        render.read_pass("depth")
    with pytest.raises(ValueError, match="channels"):
        render.read_pass("combined", channels=5)


def test_a_border_render_is_the_full_render_cropped(device, sky_environment):
    scene = _plane_scene(device, sky_environment)
    full = native.Render(scene, _top_camera(1.0), width=20, height=10, samples=2, seed=7)
    full.run()
    part = native.Render(scene, _top_camera(1.0), width=20, height=10, samples=2, seed=7,
                         border_x=5, border_y=3, border_width=8, border_height=4)
    part.run()
    assert part.read_pass().shape == (4, 8, 4)
    np.testing.assert_array_equal(part.read_pass(), full.read_pass()[3:7, 5:13])


def test_cancel_from_another_thread_while_wait_blocks(device, sky_environment):
    scene = _plane_scene(device, sky_environment)
    # Far more work than the test waits for: minutes at this size.
    render = native.Render(scene, _top_camera(1.0), width=256, height=256,
                           samples=1 << 20)
    seen = {}

    def poll_then_cancel():
        # Runs while the main thread is inside wait(): possible only because
        # the ctypes call released the GIL.
        deadline = time.monotonic() + 30
        while render.progress["passes_done"] < 1 and time.monotonic() < deadline:
            time.sleep(0.01)
        seen["progress"] = render.progress
        seen["cancelled_at"] = time.monotonic()
        render.cancel()

    render.start()
    canceller = threading.Thread(target=poll_then_cancel)
    waiting_since = time.monotonic()
    canceller.start()
    outcome = render.wait()
    returned_at = time.monotonic()
    canceller.join()
    assert outcome == "cancelled"
    assert seen["progress"]["state"] == "running"
    assert waiting_since < seen["cancelled_at"] <= returned_at
    progress = render.progress
    assert progress["state"] == "cancelled"
    assert 1 <= progress["passes_done"] < 1 << 20
    # The passes completed are on the film: the furnace value again.
    rgba = render.read_pass()
    assert abs(rgba[..., :3].mean() - ALBEDO * SKY) < 0.05 * ALBEDO * SKY
    assert render.wait() == "cancelled"  # waiting twice: the same


def test_commit_while_a_render_runs_is_busy_and_keeps_the_changes(device, sky_environment):
    scene = _plane_scene(device, sky_environment)
    render = native.Render(scene, _top_camera(1.0), width=64, height=64,
                           samples=1 << 20)  # runs until cancelled
    render.start()
    try:
        moved = np.identity(4)
        moved[2, 3] = 0.5
        scene.set_instance_transform(0, moved)
        with pytest.raises(native.SunlitBusy) as caught:
            scene.commit()
        # A status of its own, not a bad argument; still a SunlitError.
        assert caught.value.status == "SUNLIT_ERROR_BUSY"
        assert isinstance(caught.value, native.SunlitError)
        assert "running" in str(caught.value)
    finally:
        render.cancel()
        assert render.wait() == "cancelled"
    scene.commit()  # the render has ended: the staged move is built
    assert scene.info["committed"]


def test_meshes_take_numpy_arrays_without_a_second_copy(device):
    positions, indices = _quad()
    # Already float32 / uint32 in C order: passed as they are.
    params, keep = native._mesh_params(positions, indices)
    assert keep[0] is positions and keep[1] is indices
    assert params.positions == positions.ctypes.data
    # float64 positions and int64 indices: converted once, values kept.
    params, keep = native._mesh_params(positions.astype(np.float64),
                                       indices.astype(np.int64))
    assert keep[0].dtype == np.float32 and keep[1].dtype == np.uint32
    np.testing.assert_array_equal(keep[0], positions)
    # A flat array is read as rows of 3; a strided view is made contiguous.
    params, keep = native._mesh_params(positions.reshape(-1), indices.reshape(-1))
    assert params.vertex_count == 4 and params.triangle_count == 2
    wide = np.zeros((4, 6), np.float32)
    wide[:, ::2] = positions
    params, keep = native._mesh_params(wide[:, ::2], indices)
    assert keep[0].flags.c_contiguous
    np.testing.assert_array_equal(keep[0], positions)
    # The library copies at add: changing the array afterwards changes nothing.
    scene = native.Scene(device)
    scene.add_material(native.Material("lambert"))
    mine = positions.copy()
    scene.add_instance(scene.add_mesh(mine, indices))
    mine *= 10
    scene.commit()
    assert scene.info["bounds_max"] == [1.0, 1.0, 0.0]
    # Per-vertex and per-corner normals are told apart by shape.
    normals = np.tile(np.float32([0, 0, 1]), (4, 1))
    params, _ = native._mesh_params(positions, indices, normals=normals)
    assert params.normal_mode == native.ATTRIBUTE_MODES["vertex"]
    params, _ = native._mesh_params(positions, indices,
                                    normals=np.zeros((2, 3, 3), np.float32) + [0, 0, 1])
    assert params.normal_mode == native.ATTRIBUTE_MODES["corner"]


@pytest.mark.parametrize("change, words", [
    (dict(positions=np.zeros((4, 3), np.complex64)), ["positions", "real numbers"]),
    (dict(positions=np.zeros((4, 2), np.float32)), ["positions", "N x 3", "(4, 2)"]),
    (dict(indices=np.zeros((2, 3), np.float32)), ["indices", "integers"]),
    (dict(indices=np.array([[0, 1, -2]])), ["indices", "outside"]),
    (dict(indices=np.array([[0, 1, 7]], np.uint32)), ["vertex 7", "there are 4"]),
    (dict(normals=np.zeros((5, 3), np.float32)), ["normals", "(5, 3)", "per vertex"]),
    (dict(uvs=np.zeros((4, 3), np.float32)), ["uvs", "per corner"]),
    (dict(material_indices=np.zeros(3, np.uint32)), ["material_indices", "3 rows",
                                                      "expected 2"]),
    (dict(material_indices=np.zeros(2, np.float64)), ["material_indices", "integers"]),
])
def test_wrong_arrays_are_refused_by_name(device, change, words):
    positions, indices = _quad()
    arguments = dict(positions=positions, indices=indices)
    arguments.update(change)
    scene = native.Scene(device)
    with pytest.raises(ValueError) as error:
        scene.add_mesh(**arguments)
    for word in words:
        assert word in str(error.value), (word, str(error.value))


def test_library_errors_raise_with_its_message(device, sky_environment):
    scene = native.Scene(device)
    scene.add_material(native.Material("lambert"))
    positions, indices = _quad()
    scene.add_instance(scene.add_mesh(positions, indices))
    # Never committed: the library says so.
    with pytest.raises(native.SunlitError) as error:
        native.Render(scene, _top_camera(), width=8, height=8)
    assert error.value.status == "SUNLIT_ERROR_INVALID_ARGUMENT"
    assert "commit" in str(error.value)
    scene.commit()
    with pytest.raises(native.SunlitError) as error:
        native.Render(scene, _top_camera(), width=0, height=8)
    assert "width" in str(error.value)
    with pytest.raises(native.SunlitError) as error:
        scene.add_instance(99)
    assert "99" in str(error.value)
    with pytest.raises(native.SunlitError):
        scene.add_instance(0, np.zeros((4, 4)))  # singular
    with pytest.raises(ValueError, match="4 x 4"):
        scene.add_instance(0, np.eye(3))
    with pytest.raises(TypeError, match="unknown render parameter"):
        native.render_params(colour=1)
    with pytest.raises(TypeError, match="unknown camera parameter"):
        native.camera_params(zoom=2)
    with pytest.raises(ValueError, match="unknown lamp type"):
        scene.add_lamp("torch")
    lamp = scene.add_lamp("point", np.eye(4), power=10.0, color_rgb=(1, 0.5, 0.25))
    assert lamp >= 0 and scene.info["lamp_count"] == 1


@pytest.mark.parametrize("field, value, error, words", [
    ("seed", -1, ValueError, "0..18446744073709551615"),      # would wrap to 2^64 - 1
    ("seed", 1 << 64, ValueError, "outside"),
    ("width", 1 << 31, ValueError, "-2147483648..2147483647"),  # would wrap negative
    ("samples", 2.7, TypeError, "must be an integer"),          # int() would truncate
    ("samples", 16.0, TypeError, "must be an integer"),
    ("max_bounces", True, TypeError, "must be an integer"),
    ("seed", np.bool_(True), TypeError, "must be an integer"),
    ("samples", "16", TypeError, "must be an integer"),
])
def test_integer_render_parameters_take_whole_numbers_in_range(field, value, error, words):
    with pytest.raises(error) as raised:
        native.render_params(**{field: value})
    assert repr(field) in str(raised.value) and words in str(raised.value)


def test_integer_render_parameters_keep_their_value_exactly():
    top = (1 << 64) - 1
    params = native.render_params(seed=top, samples=np.int64(7), width=np.uint16(40),
                                  height=np.int32(20), noise_threshold=1)
    assert (params.seed, params.samples, params.width, params.height) == (top, 7, 40, 20)
    assert params.noise_threshold == 1.0  # a float field still takes an int


def test_sampler_by_name_or_number():
    # The default is Sobol (sunlit.h).
    assert native.render_params().sampler == native.SAMPLERS["sobol"] == 1
    assert native.render_params(sampler="sobol").sampler == native.SAMPLERS["sobol"] == 1
    assert native.render_params(sampler="independent").sampler == 0
    assert native.render_params(sampler=1).sampler == 1
    with pytest.raises(ValueError) as raised:
        native.render_params(sampler="halton")
    assert "halton" in str(raised.value) and "sobol" in str(raised.value)


def test_the_sobol_sampler_is_deterministic_and_another_image(device, sky_environment):
    scene = _plane_scene(device, sky_environment, half=0.3)
    images = []
    for sampler in ("sobol", "sobol", "independent"):
        render = native.Render(scene, _top_camera(1.0), width=16, height=8, samples=8,
                               sampler=sampler)
        render.run()
        images.append(render.read_pass("combined"))
    np.testing.assert_array_equal(images[0], images[1])
    assert not np.array_equal(images[0], images[2])
    with pytest.raises(native.SunlitError) as raised:
        native.Render(scene, _top_camera(1.0), width=16, height=8, samples=8, sampler=2)
    assert "params.sampler" in str(raised.value)


def test_mirrors_carry_the_library_defaults():
    camera = native.camera_params()
    assert camera.size == native.ctypes.sizeof(native._CameraParams)
    # sunlit.h: 50 mm on a 36 x 24 mm sensor, clip 0.1 .. 1000, focus 10.
    assert (camera.focal_length_mm, camera.sensor_width_mm, camera.sensor_height_mm) == \
        (50.0, 36.0, 24.0)
    assert (camera.clip_start, camera.clip_end, camera.focus_distance) == (0.1, 1000.0, 10.0)
    params = native.render_params(seed=3)
    # sunlit.h: 640 x 360, 64 samples, min 16, 8 bounces, RR from 3, tiles of 32.
    assert (params.width, params.height, params.samples, params.min_samples) == \
        (640, 360, 64, 16)
    assert (params.max_bounces, params.rr_start_bounce, params.tile_size) == (8, 3, 32)
    assert params.seed == 3 and params.filter_width_px == 1.5
    for cls in (native._MeshParams, native._LampParams, native._SceneInfo,
                native._CameraParams, native._RenderParams, native._RenderProgress,
                native._RenderStats):
        native.check_mirror(native.library(), cls)
        assert cls().size == native.ctypes.sizeof(cls)
    matrix = native.look_at((0, -5, 1), (0, 0, 1))
    # Blender's camera looks down its -Z: the third column is minus the view.
    np.testing.assert_allclose(matrix[:3, 2], [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(matrix[:3, 1], [0, 0, 1], atol=1e-12)


def test_draw_text_marks_only_its_box():
    picture = np.full((40, 200, 3), 100, np.uint8)
    width = native.draw_text(picture, 10, 28, "probe", height_px=20, rgb=(255, 255, 255))
    assert width == native.draw_text(None, 0, 0, "probe", height_px=20)
    assert 20 < width < 120
    changed = np.argwhere(np.any(picture != 100, axis=2))
    assert len(changed) > 50
    assert np.any(np.all(picture == 255, axis=2))  # the glyphs
    # Glyphs and halo stay within the text's box, a few halo pixels around.
    assert changed[:, 1].min() >= 10 - 3 and changed[:, 1].max() <= 10 + width + 3
    assert changed[:, 0].min() >= 28 - 20 - 3 and changed[:, 0].max() <= 28 + 8
    with pytest.raises(ValueError, match="uint8"):
        native.draw_text(np.zeros((4, 4, 3), np.float32), 0, 0, "x")
    with pytest.raises(native.SunlitError, match="4..512"):
        native.draw_text(picture, 0, 0, "x", height_px=2)


def test_two_renders_at_once_on_two_scenes(device, sky_environment):
    """Each from its own Python thread, at the same time: both give the
    furnace value, and the same pixels as when rendered alone."""
    scenes = [_plane_scene(device, sky_environment) for _ in range(2)]
    alone = native.Render(scenes[0], _top_camera(1.0), width=32, height=16, samples=8, seed=5)
    alone.run()
    renders = [native.Render(s, _top_camera(1.0), width=32, height=16, samples=8, seed=5)
               for s in scenes]
    outcomes = [None, None]

    def work(k):
        outcomes[k] = renders[k].run()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert outcomes == ["finished", "finished"]
    for render in renders:
        np.testing.assert_array_equal(render.read_pass(), alone.read_pass())
        variance = render.read_pass("variance")
        standard_error = np.sqrt(variance.sum()) / variance.size
        assert abs(render.read_pass()[..., :3].mean() - ALBEDO * SKY) < 4 * standard_error


def test_a_device_outlives_its_scenes_and_a_scene_its_renders_in_any_close_order():
    # The library's rule (sunlit_render.h): a scene's device outlives it, a
    # render's scene outlives it. Closing (or collecting) the device first
    # only marks it; it is destroyed with the last scene made on it.
    device = native.Device(1)
    scene = native.Scene(device)
    scene.add_material(native.Material("lambert", color_rgb=(0.5, 0.5, 0.5)))
    scene.add_mesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32),
                   np.array([[0, 1, 2]], np.uint32))
    scene.commit()
    render = native.Render(scene, width=4, height=4, samples=1)
    device.close()
    scene.close()
    assert device.handle.value and scene.handle.value  # both still needed by the render
    render.close()
    assert not render.handle.value and not scene.handle.value and not device.handle.value
    # The same pair in a reference cycle, collected together: the finalizers
    # run in any order (as at interpreter exit), and the device goes last
    # (under AddressSanitizer a device freed first is a use after free in
    # the scene's destroy).
    for _ in range(8):
        device = native.Device(1)
        scene = native.Scene(device)
        cycle = {"device": device, "scene": scene}
        cycle["itself"] = cycle
        device.cycle = scene.cycle = cycle
        del device, scene, cycle
        gc.collect()
