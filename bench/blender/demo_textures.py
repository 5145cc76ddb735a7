"""Textures for the demo car (bench/blender/demo.py), made here with numpy
and written as PNG files beside the demo's output, as a user's asset would
ship them:

- the tyres: a tread of grooves as a tangent-space normal map (a height
  field of ribs across the tread turned into normals), on a rubber
  Principled BSDF;
- the ground: asphalt, an sRGB albedo of speckled aggregate and a
  Non-Color ORM image (glTF's occlusion / roughness / metallic packing)
  whose G drives the Roughness through Separate Color;
- a decal on the car's flank: an RGBA image (a racing number in a white
  disc), its alpha driving the Principled BSDF's Alpha, so the body shows
  around it and its shadow is a cut-out.

The images are deterministic (fixed seeds), small (256 to 512 pixels a
side) and made in well under a second.
"""

import math
import os

import bpy
import numpy as np


def _save(pixels, path, colorspace):
    """Write an H x W x 4 float array (rows from the bottom) as an 8-bit PNG
    and load it back as a user's file is loaded."""
    height, width = pixels.shape[:2]
    image = bpy.data.images.new(os.path.basename(path), width, height, alpha=True)
    image.pixels.foreach_set(np.ascontiguousarray(pixels, dtype=np.float32).ravel())
    image.filepath_raw = path
    image.file_format = "PNG"
    image.save()
    bpy.data.images.remove(image)
    loaded = bpy.data.images.load(path)
    loaded.colorspace_settings.name = colorspace
    return loaded


def _normals_from_height(height, strength):
    """Tangent-space normals (x along +u, y along +v) of a height field,
    encoded 0.5 + 0.5 n."""
    dx = np.gradient(height, axis=1) * strength
    dy = np.gradient(height, axis=0) * strength
    n = np.stack([-dx, -dy, np.ones_like(height)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    rgba = np.ones(height.shape + (4,))
    rgba[..., :3] = 0.5 + 0.5 * n
    return rgba


def tread_image(folder):
    """Ribs across the tread (v: across its width, u: around it): eight
    grooves a turn, repeated by the UVs."""
    w, h = 256, 64
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    groove = np.clip(np.abs(((u * 8.0) % 1.0) - 0.5) * 4.0 - 0.6, 0.0, 1.0)
    centre = np.clip(np.abs(v - 0.5) * 6.0 - 0.4, 0.0, 1.0)
    height = np.minimum(groove[None, :] + centre[:, None], 1.0)
    return _save(_normals_from_height(height, 6.0), os.path.join(folder, "tread_normal.png"),
                 "Non-Color")


def asphalt_images(folder):
    """(albedo, ORM): aggregate speckles over a dark binder; roughness
    0.55 .. 0.95 with the speckles, no metal."""
    rng = np.random.default_rng(11)
    size = 256
    noise = rng.random((size, size))
    blur = (noise + np.roll(noise, 1, 0) + np.roll(noise, 1, 1) + np.roll(noise, -1, 0)
            + np.roll(noise, -1, 1)) / 5.0
    stones = np.clip((blur - 0.45) * 4.0, 0.0, 1.0)
    albedo = np.ones((size, size, 4))
    grey = 0.10 + 0.12 * stones  # linear reflectance
    albedo[..., :3] = (grey ** (1.0 / 2.2))[..., None]  # stored sRGB-encoded
    orm = np.ones((size, size, 4))
    orm[..., 0] = 1.0
    orm[..., 1] = 0.95 - 0.4 * stones
    orm[..., 2] = 0.0
    return (_save(albedo, os.path.join(folder, "asphalt_albedo.png"), "sRGB"),
            _save(orm, os.path.join(folder, "asphalt_orm.png"), "Non-Color"))


def decal_image(folder):
    """A white disc with a black ring and the number 7 in it, transparent
    around (alpha 0), the edges soft over two pixels."""
    size = 256
    y, x = np.mgrid[0:size, 0:size]
    cx = cy = size / 2.0
    r = np.hypot(x + 0.5 - cx, y + 0.5 - cy) / (size / 2.0)
    rgba = np.zeros((size, size, 4))
    disc = np.clip((0.95 - r) * size / 4.0, 0.0, 1.0)
    ring = np.clip((r - 0.8) * size / 4.0, 0.0, 1.0) * disc
    # The 7: a bar along the top and a diagonal stroke (rows from the bottom).
    bar = (np.abs(y - 0.68 * size) < 0.05 * size) & (np.abs(x - cx) < 0.22 * size)
    stroke = (np.abs((x - cx) - 0.55 * (y - 0.5 * size)) < 0.055 * size) & \
        (y > 0.22 * size) & (y < 0.7 * size)
    ink = np.maximum(ring, (bar | stroke).astype(float) * disc)
    rgba[..., :3] = (1.0 - ink)[..., None] * np.array([0.95, 0.95, 0.9])
    rgba[..., 3] = disc
    return _save(rgba, os.path.join(folder, "decal_7.png"), "sRGB")


def _uv_layer(mesh, uvs):
    """Give `mesh` a UV map with per-corner coordinates `uvs` (N x 2)."""
    layer = mesh.uv_layers.new(name="UVMap")
    layer.data.foreach_set("uv", np.asarray(uvs, dtype=np.float32).ravel())
    return layer


def _tyre_uvs(mesh, turns=3.0):
    """Per corner: u around the wheel (three repeats of the tread image per
    turn), v across it; the caps get their planar projection."""
    uvs = np.zeros((len(mesh.loops), 2))
    for polygon in mesh.polygons:
        for loop in polygon.loop_indices:
            co = mesh.vertices[mesh.loops[loop].vertex_index].co
            angle = math.atan2(co.z, co.x) / (2.0 * math.pi) % 1.0
            uvs[loop] = (angle * turns, co.y / 0.26 + 0.5)
    # A seam: the faces that straddle angle 0 get their small u's moved up.
    for polygon in mesh.polygons:
        loops = list(polygon.loop_indices)
        us = uvs[loops, 0]
        if us.max() - us.min() > 0.5 * turns:
            uvs[loops, 0] = np.where(us < 0.5 * turns, us + turns, us)
    return uvs


def _ground_uvs(mesh, tile_m=3.0):
    uvs = np.zeros((len(mesh.loops), 2))
    for loop in mesh.loops:
        co = mesh.vertices[loop.vertex_index].co
        uvs[loop.index] = (co.x / tile_m, co.y / tile_m)
    return uvs


def _principled(name):
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    tree = material.node_tree
    node = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    return material, tree, node


def _image_node(tree, image, interpolation="Linear"):
    node = tree.nodes.new("ShaderNodeTexImage")
    node.image = image
    node.interpolation = interpolation
    return node


def _separate(tree):
    """Separate Color (3.3+) or Separate RGB, whichever the Blender has."""
    try:
        return tree.nodes.new("ShaderNodeSeparateColor")
    except RuntimeError:
        return tree.nodes.new("ShaderNodeSeparateRGB")


def tyre_material(tread):
    material, tree, node = _principled("Tyre rubber")
    node.inputs["Base Color"].default_value = (0.025, 0.025, 0.025, 1.0)
    node.inputs["Roughness"].default_value = 0.75
    texture = _image_node(tree, tread)
    normal_map = tree.nodes.new("ShaderNodeNormalMap")
    normal_map.inputs["Strength"].default_value = 1.0
    tree.links.new(texture.outputs["Color"], normal_map.inputs["Color"])
    tree.links.new(normal_map.outputs["Normal"], node.inputs["Normal"])
    return material


def ground_material(albedo, orm):
    material, tree, node = _principled("Asphalt")
    colour = _image_node(tree, albedo)
    tree.links.new(colour.outputs["Color"], node.inputs["Base Color"])
    packed = _image_node(tree, orm)
    separate = _separate(tree)
    tree.links.new(packed.outputs["Color"], separate.inputs[0])
    tree.links.new(separate.outputs[1], node.inputs["Roughness"])
    return material


def decal_material(decal):
    material, tree, node = _principled("Decal 7")
    node.inputs["Roughness"].default_value = 0.3
    texture = _image_node(tree, decal)
    texture.extension = "CLIP"
    tree.links.new(texture.outputs["Color"], node.inputs["Base Color"])
    tree.links.new(texture.outputs["Alpha"], node.inputs["Alpha"])
    if hasattr(material, "blend_method"):
        material.blend_method = "HASHED"  # the viewport's; renders ignore it
    return material


def apply(scene, parts, folder):
    """Texture the tyres and the ground of the demo car (car_scene's parts)
    and put the decal on its left flank; returns what was written."""
    os.makedirs(folder, exist_ok=True)
    tread = tread_image(folder)
    albedo, orm = asphalt_images(folder)
    decal = decal_image(folder)
    wheels = parts["tyre"]
    _uv_layer(wheels[0].data, _tyre_uvs(wheels[0].data))  # one mesh for all four
    for wheel in wheels:
        # MikkTSpace takes triangles and quads only: the caps' 32-gons are
        # split (only faces of five corners or more).
        split = wheel.modifiers.new("Triangulate", "TRIANGULATE")
        split.min_vertices = 5
    tyre = tyre_material(tread)
    for wheel in wheels:
        wheel.data.materials.clear()
        wheel.data.materials.append(tyre)
    ground = parts["ground"][0]
    _uv_layer(ground.data, _ground_uvs(ground.data))
    ground.data.materials.clear()
    ground.data.materials.append(ground_material(albedo, orm))
    # The decal: a 0.55 m square just outside the body's left flank (the
    # side the camera sees), facing -Y.
    mesh = bpy.data.meshes.new("Decal")
    half, y = 0.275, -0.915
    mesh.from_pydata([(-half, y, -half), (half, y, -half), (half, y, half), (-half, y, half)],
                     [], [(0, 1, 2, 3)])
    mesh.update()
    _uv_layer(mesh, [(0, 0), (1, 0), (1, 1), (0, 1)])
    obj = bpy.data.objects.new("Decal", mesh)
    obj.location = (0.35, 0.0, 0.75)
    scene.collection.objects.link(obj)
    mesh.materials.append(decal_material(decal))
    return [image.filepath for image in (tread, albedo, orm, decal)]
