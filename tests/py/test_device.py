"""Devices, reference counts and caller buffers through the ctypes binding.

Checks that a device has the threads it was asked for, refuses bad counts
with the library's message, makes its Embree device lazily and keeps its own
last error; that a sky rendered on 1- and 2-thread devices equals the old
entry's bit for bit; that images shared by reference outlive their
creator's handle; and that numpy arrays go in and out without a copy in the
binding: Blender's RGBA bottom-up pixels, padded and row-reversed views,
grey arrays, all round-tripping exactly.
"""

import os
import sys
import threading

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402


def _pattern(height, width, channels, seed=1):
    """Distinct floats (negative ones too), float32."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-2.0, 1e4, size=(height, width, channels)).astype(
        np.float32)


# ---- devices -----------------------------------------------------------------


def test_device_threads_and_defaults():
    for count in (1, 2, 5):
        with native.Device(count) as device:
            assert device.thread_count == count
            assert device.last_error == ("SUNLIT_OK", "")
    with native.Device() as device:
        assert device.thread_count == os.sysconf("SC_NPROCESSORS_ONLN")


@pytest.mark.parametrize("count", [-1, 257])
def test_device_bad_thread_count(count):
    with pytest.raises(native.SunlitError) as error:
        native.Device(count)
    assert error.value.status == "SUNLIT_ERROR_INVALID_ARGUMENT"
    assert "thread_count %d" % count in str(error.value)


def test_devices_created_and_destroyed_many_times():
    for k in range(100):
        device = native.Device(1 + k % 3)
        assert device.thread_count == 1 + k % 3
        device.close()
        device.close()  # a second close is a no-op


def test_embree_is_lazy():
    with native.Device(2) as device:
        assert not device.has_embree
        device.init_embree()
        assert device.has_embree
        device.init_embree()  # idempotent
        assert device.has_embree
        assert device.last_error == ("SUNLIT_OK", "")


def test_device_keeps_its_last_error():
    with native.Device(2) as device, native.Device(1) as other:
        with pytest.raises(native.SunlitError) as error:
            device.render_sky(width=7)
        assert "width 7" in str(error.value)
        status, message = device.last_error
        assert status == "SUNLIT_ERROR_INVALID_ARGUMENT"
        assert "width 7" in message
        assert other.last_error == ("SUNLIT_OK", "")  # per handle
        device.clear_error()
        assert device.last_error == ("SUNLIT_OK", "")
        with pytest.raises(TypeError):
            device.render_sky(threads=2)  # the device decides


def test_device_error_from_another_thread():
    """A failure on a Python thread is kept on the device for the owner."""
    device = native.Device(2)
    caught = []

    def fail():
        try:
            device.render_sky(width=9)
        except native.SunlitError as error:
            caught.append(str(error))

    thread = threading.Thread(target=fail)
    thread.start()
    thread.join()
    assert caught and "width 9" in caught[0]
    assert "width 9" in device.last_error[1]
    device.close()


def test_sky_on_devices_is_the_old_render():
    options = dict(width=256, sun_elevation_deg=25.0, supersampling=3)
    reference, reference_info = native.render_sky(**options)
    expected = reference.to_array()
    assert expected.max() > 1e4  # the sun is in it: not a trivial match
    for count in (1, 2):
        with native.Device(count) as device:
            image, info = device.render_sky(**options)
            assert np.array_equal(image.to_array(), expected)
            assert info == reference_info
    for threads in (1, 3):
        image, _ = native.render_sky(threads=threads, **options)
        assert np.array_equal(image.to_array(), expected)


# ---- reference counts --------------------------------------------------------


def test_image_and_brdf_reference_counts():
    image = native.Image.from_array(_pattern(2, 4, 3))
    assert native.reference_count(image) == 1
    lib = native.library()
    lib.sunlit_image_retain(image.handle)     # what a scene does
    assert native.reference_count(image) == 2
    shared = native.Image(image.handle.value)  # the scene's reference
    image.close()                              # the creator lets go early
    assert native.reference_count(shared) == 1
    assert shared.to_array().shape == (2, 4, 3)  # still alive
    shared.close()

    brdf = native.Brdf.create([0, 90], [0, 180], [0, 180])
    assert native.reference_count(brdf) == 1
    lib.sunlit_brdf_retain(brdf.handle)
    assert native.reference_count(brdf) == 2
    lib.sunlit_brdf_release(brdf.handle)
    assert native.reference_count(brdf) == 1
    brdf.close()


# ---- caller buffers ----------------------------------------------------------


def test_blender_pixels_bottom_up_round_trip():
    """Blender hands over a flat float32 RGBA array, bottom row first."""
    height, width = 6, 9
    rgba = _pattern(height, width, 4)
    flat = rgba.reshape(-1).copy()  # as image.pixels.foreach_get fills it
    image = native.image_from_buffer(flat.reshape(height, width, 4),
                                     flip_vertical=True)
    top_down = image.to_array()
    assert np.array_equal(top_down, rgba[::-1, :, :3])  # alpha dropped
    back = native.image_to_buffer(image, channels=4, flip_vertical=True)
    assert np.array_equal(back[:, :, :3], rgba[:, :, :3])
    assert np.all(back[:, :, 3] == 1.0)
    back_flat = np.empty(height * width * 4, np.float32)  # Blender's buffer
    native.image_to_buffer(image, 4, True, out=back_flat.reshape(height, width, 4))
    assert np.array_equal(back_flat.reshape(height, width, 4), back)


def test_views_are_passed_without_a_copy():
    """A padded view (a crop of a wider array) and a row-reversed view reach
    the library as the array's own memory."""
    wide = _pattern(5, 12, 4)
    crop = wide[:, 2:9, :]  # row stride 12 * 16 bytes, not packed
    array, pointer, stride, flipped, channels = native._buffer_view(crop, False)
    assert array is crop
    assert pointer == crop.ctypes.data
    assert stride == 12 * 4 * 4 and not flipped and channels == 4
    image = native.image_from_buffer(crop)
    assert np.array_equal(image.to_array(), crop[:, :, :3])

    reversed_rows = wide[::-1]  # negative row stride
    _, pointer, stride, flipped, _ = native._buffer_view(reversed_rows, False)
    assert pointer == wide.ctypes.data  # the last row of the view
    assert stride == 12 * 4 * 4 and flipped
    image = native.image_from_buffer(reversed_rows)
    assert np.array_equal(image.to_array(), wide[::-1, :, :3])
    image = native.image_from_buffer(reversed_rows, flip_vertical=True)
    assert np.array_equal(image.to_array(), wide[:, :, :3])


def test_writing_into_a_padded_view_keeps_the_padding():
    image = native.Image.from_array(_pattern(4, 5, 3, seed=7))
    target = np.full((4, 8, 4), -7.0, np.float32)
    view = target[:, :5, :]
    native.image_to_buffer(image, channels=4, out=view)
    assert np.array_equal(view[:, :, :3], image.to_array())
    assert np.all(view[:, :, 3] == 1.0)
    assert np.all(target[:, 5:, :] == -7.0)  # the stride's padding untouched
    rgb = native.image_to_buffer(image, channels=3)
    assert np.array_equal(rgb, image.to_array())
    upside_down = np.empty((4, 5, 3), np.float32)[::-1]
    native.image_to_buffer(image, channels=3, out=upside_down)
    assert np.array_equal(upside_down, image.to_array())


def test_grey_one_pixel_and_converted_inputs():
    grey = np.array([[0.5, 2.0, -1.0], [4.0, np.nan, 6.0]], np.float32)
    image = native.image_from_buffer(grey)
    pixels = image.to_array()
    assert pixels.shape == (2, 3, 3)
    for channel in range(3):  # replicated, NaN kept as given
        np.testing.assert_array_equal(pixels[:, :, channel], grey)
    one = native.image_from_buffer(np.array([[[1.0, 2.0, 3.0, 0.0]]],
                                            np.float32), flip_vertical=True)
    assert one.width == 1 and one.height == 1
    assert np.array_equal(native.image_to_buffer(one, 4),
                          np.array([[[1.0, 2.0, 3.0, 1.0]]], np.float32))
    # float64 or channel-strided input: converted once, same result.
    doubles = _pattern(3, 4, 3).astype(np.float64)
    assert np.array_equal(native.image_from_buffer(doubles).to_array(),
                          doubles.astype(np.float32))


def test_buffer_bad_input():
    with pytest.raises(native.SunlitError) as error:
        native.image_from_buffer(np.zeros((2, 2, 2), np.float32))
    assert "2 channels" in str(error.value)
    with pytest.raises(ValueError):
        native.image_from_buffer(np.zeros((2, 2, 2, 2), np.float32))
    image = native.Image.from_array(np.zeros((2, 3, 3), np.float32))
    with pytest.raises(ValueError):
        native.image_to_buffer(image, 4, out=np.zeros((3, 2, 4), np.float32))
    with pytest.raises(ValueError):  # not float32: the library cannot write it
        native.image_to_buffer(image, 4, out=np.zeros((2, 3, 4), np.float64))
    with pytest.raises(native.SunlitError) as error:
        native.image_to_buffer(image, channels=2)
    assert "2 channels" in str(error.value)
    read_only = np.zeros((2, 3, 3), np.float32)
    read_only.flags.writeable = False
    with pytest.raises(ValueError):
        native.image_to_buffer(image, 3, out=read_only)
