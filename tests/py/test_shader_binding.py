"""Textures and shading programs through the ctypes binding
(addon/sunlit/native.py: Texture, ShaderOp, Shader, the Material's *_input
fields and shader, Scene.add_mesh's attributes and texspace).

Values are checked against what the header documents for each opcode and
colour space (sunlit.h, "textures and shading programs"): a texel read with
Closest interpolation is the stored value (sRGB decoded by IEC 61966-2-1), a
Math op is its formula, an attribute is what the shading point gives. The
end-to-end check renders an emitting quad whose emission is an image
texture: each pixel of an orthographic view straight at it sees one texel.
"""
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "addon"))
from sunlit import native  # noqa: E402


def srgb_to_linear(c):
    """IEC 61966-2-1 decoding."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


# A 4 x 2 RGBA image, bottom row first (Blender's order): texel (i, j) has
# red i / 3 and green j, blue 0.25, alpha 1 but texel (0, 0), 0.5.
def _pixels():
    pixels = np.zeros((2, 4, 4), np.float32)
    for j in range(2):
        for i in range(4):
            pixels[j, i] = (i / 3.0, float(j), 0.25, 1.0)
    pixels[0, 0, 3] = 0.5
    return pixels


def _texel_centre(i, j, width=4, height=2):
    return (i + 0.5) / width, (j + 0.5) / height


def test_float_pixels_are_read_as_stored_bottom_row_first():
    texture = native.Texture.from_pixels(_pixels(), colorspace="linear")
    info = texture.info
    assert (info["width"], info["height"], info["channels"]) == (4, 2, 4)
    assert info["bits_per_channel"] == 32
    for j in range(2):
        for i in range(4):
            rgba = texture.lookup(*_texel_centre(i, j), interpolation="closest")
            assert rgba == pytest.approx(_pixels()[j, i], abs=1e-6), (i, j)


def test_byte_pixels_stay_8_bit_and_srgb_is_decoded():
    stored = np.rint(_pixels() * 255).astype(np.uint8)
    texture = native.Texture.from_pixels(stored, colorspace="srgb")
    assert texture.info["bits_per_channel"] == 8
    rgba = texture.lookup(*_texel_centre(2, 1), interpolation="closest")
    expected = srgb_to_linear(stored[1, 2, :3] / 255.0)
    assert rgba[:3] == pytest.approx(expected, abs=1e-4)
    # Alpha is never decoded.
    assert rgba[3] == pytest.approx(1.0, abs=1e-6)
    data = native.Texture.from_pixels(stored, colorspace="data")
    assert data.lookup(*_texel_centre(2, 1), interpolation="closest")[:3] == \
        pytest.approx(stored[1, 2, :3] / 255.0, abs=1e-6)


def test_alpha_modes():
    premultiplied = _pixels()
    premultiplied[..., :3] *= premultiplied[..., 3:]
    texture = native.Texture.from_pixels(premultiplied, colorspace="linear",
                                         alpha="premultiplied")
    # Straight again after the lookup: texel (0, 0) of alpha 0.5.
    assert texture.lookup(*_texel_centre(0, 0), interpolation="closest") == \
        pytest.approx(_pixels()[0, 0], abs=1e-6)
    ignored = native.Texture.from_pixels(_pixels(), colorspace="linear", alpha="ignore")
    assert ignored.lookup(*_texel_centre(0, 0), interpolation="closest")[3] == 1.0


def test_extension_modes():
    texture = native.Texture.from_pixels(_pixels(), colorspace="linear")
    u, v = _texel_centre(1, 0)
    closest = {"interpolation": "closest"}
    assert texture.lookup(u + 1.0, v, extension="repeat", **closest) == \
        pytest.approx(texture.lookup(u, v, **closest), abs=1e-6)
    assert texture.lookup(u + 1.0, v, extension="clip", **closest) == \
        pytest.approx([0, 0, 0, 0], abs=1e-6)
    assert texture.lookup(5.0, v, extension="extend", **closest) == \
        pytest.approx(_pixels()[0, 3], abs=1e-6)


def _write_ppm(path, rgb):
    """A binary PPM (P6) of an H x W x 3 uint8 array, top row first."""
    height, width, _ = rgb.shape
    with open(path, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (width, height))
        f.write(np.ascontiguousarray(rgb, np.uint8).tobytes())


def test_a_file_is_read_and_a_missing_one_named(tmp_path):
    rgb = np.zeros((2, 2, 3), np.uint8)
    rgb[0, 0] = (255, 0, 0)      # top left
    rgb[1, 1] = (0, 0, 255)      # bottom right
    path = tmp_path / "square.ppm"
    _write_ppm(path, rgb)
    texture = native.Texture.load(path, colorspace="data")
    assert texture.info["width"] == 2
    # v = 0 is the bottom row: the file's last row.
    assert texture.lookup(0.25, 0.75, interpolation="closest")[:3] == \
        pytest.approx([1, 0, 0], abs=1e-6)
    assert texture.lookup(0.75, 0.25, interpolation="closest")[:3] == \
        pytest.approx([0, 0, 1], abs=1e-6)
    missing = tmp_path / "no-such-image.png"
    with pytest.raises(native.SunlitError) as error:
        native.Texture.load(missing)
    assert "no-such-image.png" in str(error.value)


def test_bad_texture_arguments_are_refused():
    with pytest.raises(ValueError):
        native.Texture()
    with pytest.raises(ValueError):
        native.Texture.from_pixels(np.zeros((2, 2, 5), np.float32))
    with pytest.raises(ValueError):
        native.Texture.from_pixels(_pixels(), colorspace="rec2020")


def test_texture_cache_memory_is_reported():
    native.Texture.from_pixels(_pixels()).lookup(0.5, 0.5)
    assert native.texture_cache_memory() >= 0


def test_math_swizzle_and_constants():
    M = native.MATH_OPERATIONS
    ops = [
        native.ShaderOp("constant", 0, constant=(0.6, 2.0, -1.0, 0.25)),
        # r1.x = r0.x squared (the GGX alpha of a roughness).
        native.ShaderOp("math", 1, (0, 0), mode=M["multiply"]),
        # r2 = (r0.y, r0.z, r0.w, r0.x): component k from register in[k].
        native.ShaderOp("swizzle", 2, (0, 0, 0, 0), mode=1 | 2 << 2 | 3 << 4 | 0 << 6),
        # clamped: 0.6 + 2 -> 1
        native.ShaderOp("math", 3, (0, 2), mode=M["add"], constant=(1, 0, 0, 0)),
        native.ShaderOp("math", 4, (0, 2), mode=M["divide"]),
        native.ShaderOp("vector-math", 5, (0, 0), mode=native.VECTOR_MATH_OPERATIONS["dot-product"]),
    ]
    shader = native.Shader(ops)
    assert shader.register_count == 6
    registers = shader.evaluate()
    assert registers.shape == (6, 4)
    assert registers[0] == pytest.approx([0.6, 2.0, -1.0, 0.25])
    assert registers[1][0] == pytest.approx(0.36, abs=1e-6)
    assert registers[2] == pytest.approx([2.0, -1.0, 0.25, 0.6])
    assert registers[3][0] == 1.0
    assert registers[4][0] == pytest.approx(0.3, abs=1e-6)
    assert registers[5][0] == pytest.approx(0.36 + 4 + 1, abs=1e-5)


def test_inputs_attributes_and_the_image_at_the_uv():
    texture = native.Texture.from_pixels(_pixels(), colorspace="linear")
    ops = [
        native.ShaderOp("input", 0, mode=native.SHADER_INPUTS["uv"]),
        native.ShaderOp("image", 1, (0,), mode=native.TEXTURE_INTERPOLATIONS["closest"]
                        | native.TEXTURE_EXTENSIONS["repeat"] << 4, resource=0),
        native.ShaderOp("attribute", 2, resource=1),
        native.ShaderOp("input", 3, mode=native.SHADER_INPUTS["position"]),
    ]
    shader = native.Shader(ops, textures=[texture], attribute_names=["", "Col"])
    assert shader.attribute_names == ["", "Col"]
    attributes = np.array([[0, 0, 0, 0], [0.1, 0.2, 0.3, 0.4]])
    registers = shader.evaluate(uv=_texel_centre(3, 1), position=(1, 2, 3),
                                attributes=attributes)
    assert registers[1] == pytest.approx(_pixels()[1, 3], abs=1e-6)
    assert registers[2] == pytest.approx([0.1, 0.2, 0.3, 0.4], abs=1e-6)
    assert registers[3][:3] == pytest.approx([1, 2, 3])
    # The program keeps its textures: the Python object may go.
    del texture
    assert shader.evaluate(uv=_texel_centre(0, 1))[1] == pytest.approx(_pixels()[1, 0],
                                                                        abs=1e-6)
    with pytest.raises(ValueError):
        shader.evaluate(attributes=np.zeros((3, 4)))
    with pytest.raises(TypeError):
        shader.evaluate(colour=(1, 2, 3))


def test_a_bad_op_is_refused_naming_it():
    ops = [native.ShaderOp("constant", 0, constant=(1, 1, 1, 1)),
           native.ShaderOp("image", 1, (0,), resource=3)]
    with pytest.raises(native.SunlitError) as error:
        native.Shader(ops)
    assert "op 1" in str(error.value)
    with pytest.raises(ValueError):
        native.ShaderOp("no-such-opcode", 0)
    with pytest.raises(ValueError):
        native.ShaderOp("math", 0, (0, 1, 2, 3, 4))


def test_material_inputs_read_the_program():
    shader = native.Shader([native.ShaderOp("constant", 0, constant=(0.2, 0.4, 0.6, 1))])
    lambert = native.Material("lambert", color_input=0, shader=shader)
    assert lambert.handle.value
    child = native.Material("conductor", fresnel_schlick=1, color_input=0, roughness_input=0)
    root = native.Material("mix", base=lambert, second=child, mix_weight_input=0,
                           shader=shader, normal_input=-1, alpha_input=0)
    assert root.handle.value
    # A register past the program's is refused.
    with pytest.raises(native.SunlitError):
        native.Material("lambert", color_input=5, shader=shader)


def _quad():
    positions = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    indices = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
    uvs = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    return positions, indices, uvs


def test_mesh_attributes_and_texspace_are_taken_and_checked():
    positions, indices, uvs = _quad()
    scene = native.Scene()
    scene.add_material(native.Material("lambert"))
    colours = np.tile([[0.5, 0.25, 1.0, 1.0]], (4, 1)).astype(np.float32)
    tangents = np.tile([[1, 0, 0, 1]], (6, 1)).astype(np.float32).reshape(2, 3, 4)
    mesh = scene.add_mesh(positions, indices, uvs=uvs,
                          attributes=[("Col", "generic", colours, "vertex"),
                                      ("", "tangent", tangents),
                                      ("UVMap", "generic", uvs[indices])],
                          texspace=((0, 0, 0), (1, 1, 1)))
    scene.add_instance(mesh)
    scene.commit()
    with pytest.raises(ValueError) as error:
        scene.add_mesh(positions, indices, attributes=[("Col", "generic",
                                                        np.zeros((5, 4), np.float32))])
    assert "'Col'" in str(error.value)
    with pytest.raises(ValueError):
        scene.add_mesh(positions, indices, attributes=[("Col", "colour", colours)])


def test_an_image_emission_renders_texel_by_texel():
    """An emitting quad filling an orthographic view: its emission is the
    texture at the default UV map, so pixel columns and rows show the
    texels (4 x 2 pixels on 4 x 2 texels, one texel each)."""
    pixels = _pixels()
    texture = native.Texture.from_pixels(pixels, colorspace="linear")
    shader = native.Shader(
        [native.ShaderOp("input", 0, mode=native.SHADER_INPUTS["uv"]),
         native.ShaderOp("image", 1, (0,), mode=native.TEXTURE_INTERPOLATIONS["closest"])],
        textures=[texture])
    scene = native.Scene()
    scene.add_material(native.Material("emission", emission_rgb=(0, 0, 0), emission_input=1,
                                       shader=shader))
    positions, indices, uvs = _quad()
    scene.add_instance(scene.add_mesh(positions, indices, uvs=uvs))
    scene.commit()
    camera = native.camera_params("orthographic",
                                  matrix=native.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0)),
                                  ortho_scale=2.0)
    render = native.Render(scene, camera, width=4, height=2, samples=16, seed=1,
                           filter_width_px=0.01)
    render.run()
    image = render.read_pass("combined", flip=True)  # bottom row first, as the texture
    for j in range(2):
        for i in range(4):
            assert image[j, i, :3] == pytest.approx(pixels[j, i, :3], abs=2e-3), (i, j)
