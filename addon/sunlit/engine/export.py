"""The evaluated depsgraph into a native.Scene: meshes (modifiers applied),
their instances, Blender's lamps, and the scene camera's parameters.

Arrays go from Blender to the library through `foreach_get` into numpy
buffers and from there through ctypes, never through a Python loop per
vertex or triangle (docs/addon.md, "Export and its speed"). The library
copies every array once (sunlit_scene_add_mesh), so the Blender mesh is
released right after.

Instances: every entry of `depsgraph.object_instances` whose geometry is
the same evaluated mesh (particles, collection instances, geometry-nodes
instances, and objects sharing one mesh without modifiers) becomes one
library mesh placed by several instances (Embree instancing), never a copy.
"""

import math
import time

import numpy as np

from .. import compat, native

# Object types that evaluate to a mesh (to_mesh works on them).
GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "META", "FONT", "CURVES_LEGACY"}

# Blender's area-lamp shapes and the library's lamp kinds (sunlit.h,
# sunlit_lamp_type); an ellipse is the library's disk with two diameters.
AREA_SHAPES = {"SQUARE": "area-rectangle", "RECTANGLE": "area-rectangle",
               "DISK": "area-disk", "ELLIPSE": "area-disk"}


class ExportError(RuntimeError):
    """The scene cannot be rendered as it is; the message names the object
    and the problem."""


class ExportStats:
    """What export_scene added, how long it took and what it warned about."""

    def __init__(self):
        self.meshes = 0              # library meshes (one per distinct mesh)
        self.instances = 0           # library instances placing them
        self.triangles = 0           # triangles stored (once per mesh)
        self.instanced_triangles = 0  # triangles placed (set after the commit)
        self.lamps = 0
        self.holdouts = 0            # instances held out (object or collection Holdout)
        self.camera_invisible = 0    # instances the camera does not see (Ray Visibility)
        self.shadow_catchers = 0     # instances that are shadow catchers
        self.pass_indices = {}       # instance id -> its object's pass index (IndexOB)
        self.instance_names = {}     # instance id -> (object name, asset name): Cryptomatte
        self.light_groups = {}       # the view layer's Light Groups: name -> index
        self.skipped = []            # names of objects with no faces
        # Objects placed directly (not through an instancer): original
        # object's address -> ("instance", id) or ("lamp", id), so that the
        # viewport can move them without exporting again.
        self.placements = {}
        # Their Shadow Terminator offsets as exported (address -> (geometry,
        # shading)): the viewport sends a changed one without an export.
        self.terminators = {}
        self.warnings = []           # each once
        self.seconds = 0.0

    def warn(self, text):
        if text not in self.warnings:
            self.warnings.append(text)

    def as_dict(self):
        return {name: getattr(self, name) for name in
                ("meshes", "instances", "triangles", "instanced_triangles",
                 "lamps", "skipped", "warnings", "seconds")}


def _matrix(matrix_world):
    """A mathutils 4 x 4 Matrix as a row-major float64 array. Row by row:
    np.array(matrix) goes through the sequence protocol per element (13 us
    a matrix under 3.4, this 2 us: it counts per instance)."""
    return np.array([matrix_world[0][:], matrix_world[1][:], matrix_world[2][:],
                     matrix_world[3][:]], dtype=np.float64)


def mesh_arrays(mesh, attributes=(), warn=None):
    """The arrays of `mesh` as native.Scene.add_mesh takes them: positions
    (N x 3 float32), indices (M x 3 uint32), normals (None for flat
    shading, N x 3 per vertex or M x 3 x 3 per corner), uvs (M x 3 x 2 of
    the render UV map, or None), the Blender material index of each
    triangle (M int32), the named `attributes` the materials' programs
    read (mesh_attributes) and the texture space. None for a mesh without
    faces."""
    mesh.calc_loop_triangles()
    triangles = mesh.loop_triangles
    count = len(triangles)
    if count == 0:
        return None
    positions = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", positions)
    indices = np.empty(3 * count, dtype=np.int32)
    triangles.foreach_get("vertices", indices)
    slots = np.empty(count, dtype=np.int32)
    triangles.foreach_get("material_index", slots)
    domain = compat.normals_domain(mesh)
    corners = None
    if domain == "FACE":
        normals = None  # the library shades with the face normal
    elif domain == "POINT":
        normals = compat.vertex_normals(mesh)
    else:
        corners = np.empty(3 * count, dtype=np.int32)
        triangles.foreach_get("loops", corners)
        normals = compat.corner_normals(mesh)[corners].reshape(count, 3, 3)
    uv_corners = compat.active_uv_corners(mesh)
    uvs = None
    if uv_corners is not None or attributes:
        if corners is None:
            corners = np.empty(3 * count, dtype=np.int32)
            triangles.foreach_get("loops", corners)
    if uv_corners is not None:
        uvs = uv_corners[corners].reshape(count, 3, 2)
    named = (mesh_attributes(mesh, attributes, corners, triangles, warn or (lambda text: None))
             if attributes else [])
    # int32 and uint32 share their bytes: a view, not a copy.
    return {"positions": positions.reshape(-1, 3),
            "indices": indices.view(np.uint32).reshape(-1, 3),
            "normals": normals, "uvs": uvs, "slots": slots, "attributes": named,
            "texspace": compat.texture_space(mesh)}


def mesh_attributes(mesh, needed, corners, triangles, warn):
    """The named attributes of `mesh` that the materials' programs read,
    as native.Scene.add_mesh takes them: [(name, kind, array, mode)].

    `needed` holds (name, "generic" or "tangent") pairs (the materials'
    MaterialBuild.attributes). A generic name is a UV map (per corner,
    2 components), else a colour or other float attribute of the mesh
    (per vertex or per corner; a face attribute is spread to its corners);
    compile.DEFAULT_COLOR_ATTRIBUTE names the render colour attribute.
    A one-component attribute is given as (f, f, f, 1) and a vector as
    (x, y, z, 1), so that the Attribute node's Color, Fac (the average of
    x, y, z) and Alpha read what Cycles gives. A tangent is Blender's
    MikkTSpace tangent of that UV map ("" the render UV map), computed
    only when a Normal Map asks for it (calc_tangents takes time); where
    Blender cannot compute it the library derives one per face from the
    UV map. Missing names are left out: the program reads zeros, as
    Cycles does."""
    from ..materials import compile  # the add-on's, loaded with it

    count = len(triangles)
    out = []
    render_layer = compat.render_uv_layer(mesh)
    for name, kind in sorted(needed):
        if kind == "tangent":
            layer = render_layer if name == "" else mesh.uv_layers.get(name)
            if layer is None:
                continue
            tangents = compat.corner_tangents(mesh, layer.name)
            if tangents is None:
                warn("mesh '%s': Blender cannot compute the tangents of UV map '%s' (faces "
                     "of more than four corners): the normal map uses per-face tangents"
                     % (mesh.name, layer.name))
                continue
            out.append((name, "tangent", tangents[corners].reshape(count, 3, 4), "corner"))
            continue
        layer = mesh.uv_layers.get(name) if name else render_layer
        if layer is not None:
            values = compat.uv_corners(layer, len(mesh.loops))
            out.append((name, "generic", values[corners].reshape(count, 3, 2), "corner"))
            continue
        lookup = (compat.default_color_attribute_name(mesh)
                  if name == compile.DEFAULT_COLOR_ATTRIBUTE else name)
        found = compat.attribute_values(mesh, lookup) if lookup else None
        if found is None:
            continue
        values, domain = found
        if values.shape[1] == 1:
            values = np.concatenate([np.repeat(values, 3, axis=1),
                                     np.ones_like(values)], axis=1)
        elif values.shape[1] == 3:
            values = np.concatenate([values, np.ones_like(values[:, :1])], axis=1)
        if domain == "POINT":
            out.append((name, "generic", values, "vertex"))
        elif domain == "CORNER":
            out.append((name, "generic", values[corners].reshape(count, 3, -1), "corner"))
        else:  # FACE: each triangle's polygon, on its three corners
            polygons = np.empty(count, dtype=np.int32)
            triangles.foreach_get("polygon_index", polygons)
            out.append((name, "generic", np.repeat(values[polygons], 3, axis=0)
                        .reshape(count, 3, -1), "corner"))
    return out


def _slot_materials(obj, mesh):
    """The Blender materials of an evaluated object's slots (an object's
    own link='OBJECT' slots included), else its mesh's."""
    slots = [slot.material for slot in obj.material_slots]
    if not slots and mesh is not None:
        slots = list(mesh.materials)
    return slots


class _Exporter:
    def __init__(self, depsgraph, scene_native, materials, stats):
        self.depsgraph = depsgraph
        self.scene = scene_native
        self.materials = materials
        self.stats = stats
        # The view layer's Light Groups, name -> index (compat); the render
        # takes them from the stats.
        self.light_groups = compat.light_group_indices(depsgraph.view_layer)
        stats.light_groups = self.light_groups
        # (evaluated data pointer, material indices) -> library mesh id, or
        # None for geometry without faces.
        self.meshes = {}

    def _native_materials(self, blender_materials):
        if not blender_materials:
            blender_materials = [None]
        return tuple(self.materials.material_index(self.scene, m)
                     for m in blender_materials)

    def _attributes(self, materials):
        """The mesh attributes the library materials `materials` read."""
        lookup = getattr(self.materials, "attributes", None)
        needed = set()
        if lookup is not None:
            for index in materials:
                needed |= lookup(index)
        return needed

    def _add_mesh(self, obj, key_data):
        """The library mesh for evaluated `obj`, exported on first sight."""
        # The evaluated mesh's address is shared by every instance of the
        # same geometry (particles, collections, geometry nodes) and by
        # objects sharing a mesh without modifiers; an object with
        # modifiers has its own. The original mesh (`obj.original.data`)
        # would merge two objects whose modifiers differ. The slots'
        # materials are part of the key: an object's own (link='OBJECT')
        # materials on a shared mesh make another library mesh.
        data = obj.data if hasattr(obj.data, "materials") else None
        materials = self._native_materials(_slot_materials(obj, data))
        key = (key_data, materials)
        if key in self.meshes:
            return self.meshes[key]
        attributes = self._attributes(materials)
        mesh = obj.to_mesh()
        try:
            arrays = (mesh_arrays(mesh, attributes, self.stats.warn)
                      if mesh is not None else None)
            if arrays is None:
                self.meshes[key] = None
                if obj.name not in self.stats.skipped:
                    self.stats.skipped.append(obj.name)
                    self.stats.warn("object '%s' has no faces: not rendered" % obj.name)
                return None
            table = np.asarray(materials, dtype=np.uint32)
            slots = np.clip(arrays["slots"], 0, len(materials) - 1)
            if len(materials) == 1 or (slots == slots[0]).all():
                per_triangle, single = None, int(table[slots[0]])
            else:
                per_triangle, single = table[slots], 0
            mesh_id = self.scene.add_mesh(
                arrays["positions"], arrays["indices"], normals=arrays["normals"],
                uvs=arrays["uvs"], material_indices=per_triangle, material=single,
                attributes=arrays["attributes"] or None, texspace=arrays["texspace"])
        finally:
            obj.to_mesh_clear()
        self.meshes[key] = mesh_id
        self.stats.meshes += 1
        self.stats.triangles += len(arrays["indices"])
        return mesh_id

    def geometry(self, instance):
        obj = instance.object
        data = obj.data
        key_data = data.as_pointer() if data is not None else obj.as_pointer()
        mesh_id = self._add_mesh(obj, key_data)
        if mesh_id is None:
            return
        matrix_world = instance.matrix_world
        # mathutils' determinant: 0.06 us where numpy's takes 5.
        if abs(matrix_world.to_3x3().determinant()) <= 1e-12:
            self.stats.warn("object '%s' has a zero scale: not rendered" % obj.name)
            return
        instance_id = self.scene.add_instance(mesh_id, _matrix(matrix_world))
        # Per object, as in Cycles: a particle's or collection's instance
        # takes the instanced object's settings.
        terminator = compat.shadow_terminator(obj)
        self.scene.set_instance_shadow_terminator(instance_id, *terminator)
        # Holdout, of the object or of its collection; an instance takes
        # its parent's when the parent is held out, as Cycles' sync does.
        parent = instance.parent if instance.is_instance else None
        if compat.holdout(obj, self.depsgraph.view_layer) or (
                parent is not None and compat.holdout(parent, self.depsgraph.view_layer)):
            self.scene.set_instance_holdout(instance_id, True)
            self.stats.holdouts += 1
        # Indirect Only (of the collection): seen by every ray but the
        # camera's, which is how Cycles renders it (its objects are in the
        # shadows and reflections only).
        layer = self.depsgraph.view_layer
        if not compat.camera_visible(obj) or compat.indirect_only(obj, layer) or (
                parent is not None and (not compat.camera_visible(parent)
                                        or compat.indirect_only(parent, layer))):
            self.scene.set_instance_camera_visible(instance_id, False)
            self.stats.camera_invisible += 1
        # Ray Visibility > Diffuse, Glossy, Transmission.
        own = compat.bounce_visible(obj)
        parents = compat.bounce_visible(parent) if parent is not None else own
        for ray, visible in own.items():
            if not (visible and parents[ray]):
                self.scene.set_instance_bounce_visible(instance_id, ray, False)
        if not compat.shadow_visible(obj) or (
                parent is not None and not compat.shadow_visible(parent)):
            self.scene.set_instance_shadow_visible(instance_id, False)
        # Shadow Catcher, of the object or of its instancer (Cycles' sync
        # takes either).
        if compat.shadow_catcher(obj) or (
                parent is not None and compat.shadow_catcher(parent)):
            self.scene.set_instance_shadow_catcher(instance_id, True)
            self.stats.shadow_catchers += 1
        self.stats.instances += 1
        # Object > Shading > Light Group: its emission's group; an instance
        # takes the instanced object's.
        group = compat.light_group_of(obj, self.light_groups)
        if group >= 0:
            self.scene.set_instance_light_group(instance_id, group)
        # Object > Relations > Pass Index, for the IndexOB pass (an
        # instance takes the instanced object's, as Cycles' object_pass_id).
        self.stats.pass_indices[instance_id] = int(getattr(obj, "pass_index", 0))
        # Cryptomatte Object and Asset: the object's name, and its topmost
        # parent's (Cycles' asset name).
        top = obj
        while top.parent is not None:
            top = top.parent
        self.stats.instance_names[instance_id] = (obj.name, top.name)
        if not instance.is_instance:
            self.stats.placements[obj.original.as_pointer()] = ("instance", instance_id)
            self.stats.terminators[obj.original.as_pointer()] = terminator

    def lamp(self, instance):
        lamp = lamp_params(instance.object, instance.matrix_world, self.stats)
        if lamp is None:
            return
        lamp_id = self.scene.add_lamp(lamp[0], lamp[1], **lamp[2])
        set_lamp_visibility(self.scene, lamp_id, instance.object)
        group = compat.light_group_of(instance.object, self.light_groups)
        if group >= 0:
            self.scene.set_lamp_light_group(lamp_id, group)
        self.stats.lamps += 1
        if not instance.is_instance:
            self.stats.placements[instance.object.original.as_pointer()] = ("lamp", lamp_id)


def set_lamp_visibility(scene, lamp_id, light_obj):
    """A light's Ray Visibility > Diffuse, Glossy, Transmission, each set
    (not only the unseen ones), so that an update in the viewport also
    brings a kind back."""
    for ray, visible in compat.bounce_visible(light_obj).items():
        scene.set_lamp_bounce_visible(lamp_id, ray, visible)


def lamp_params(obj, matrix_world, stats):
    """(library lamp kind, matrix, fields) of a Blender lamp object, with
    Cycles' power conventions (docs/rendering.md, "Lamps"): point and spot
    power in W over 4 pi sr, area power over 4 x area, sun strength =
    irradiance; None (with a warning in `stats`) for what cannot be
    rendered. Cycles 4+'s area lamps are brighter by 4 / pi
    (compat.area_lamp_power_scale)."""
    light = obj.data
    matrix = _matrix(matrix_world)
    # The library takes rigid frames (sunlit.h): the object's scale is
    # taken out, and folded into an area lamp's size as Cycles does.
    scale = np.linalg.norm(matrix[:3, :3], axis=0)
    if scale.min() <= 1e-12:
        stats.warn("lamp '%s' has a zero scale: not rendered" % obj.name)
        return None
    matrix[:3, :3] /= scale
    fields = {"color_rgb": tuple(light.color), "power": float(light.energy)}
    kind = light.type
    if kind == "POINT":
        lamp = "point"
        fields["radius"] = float(light.shadow_soft_size)
    elif kind == "SPOT":
        lamp = "spot"
        fields["radius"] = float(light.shadow_soft_size)
        fields["spot_size_deg"] = math.degrees(light.spot_size)
        fields["spot_blend"] = float(light.spot_blend)
    elif kind == "AREA":
        lamp = AREA_SHAPES[light.shape]
        size_y = light.size_y if light.shape in {"RECTANGLE", "ELLIPSE"} else light.size
        fields["size_x"] = float(light.size) * scale[0]
        fields["size_y"] = float(size_y) * scale[1]
        area = fields["size_x"] * fields["size_y"] * (math.pi / 4 if lamp == "area-disk" else 1)
        fields["power"] *= compat.area_lamp_power_scale(light, area)
        spread = getattr(light, "spread", math.pi)
        if spread < math.pi - 1e-6:
            stats.warn("area lamp '%s': a spread of %.0f° is not supported "
                       "(rendered as 180°)" % (obj.name, math.degrees(spread)))
    elif kind == "SUN":
        lamp = "sun"  # Blender's Strength is the irradiance, W/m^2
        fields["angle_deg"] = min(math.degrees(light.angle), 179.0)
    else:
        stats.warn("lamp '%s' of type %s is not supported" % (obj.name, kind))
        return None
    if getattr(light, "use_nodes", False) and light.node_tree is not None:
        stats.warn("lamp '%s': light nodes are not supported (its colour "
                   "and power are used)" % obj.name)
    visible = compat.camera_visible(obj)
    if kind in {"POINT", "SPOT"} and fields["radius"] <= 0:
        visible = False
    fields["visible_to_camera"] = int(visible)
    return lamp, matrix, fields


def export_scene(depsgraph, scene_native, materials, *, stats=None):
    """Add every visible mesh and lamp of the evaluated `depsgraph` to
    `scene_native` (a native.Scene, not committed here); `materials` is a
    materials.export.MaterialCache (material_index(scene, material)).
    Returns ExportStats. Raises ExportError naming the object when the
    library refuses its data."""
    stats = stats if stats is not None else ExportStats()
    start = time.perf_counter()
    exporter = _Exporter(depsgraph, scene_native, materials, stats)
    for instance in depsgraph.object_instances:
        # show_self is False for an instancer that hides itself (particle
        # emitters, the empty of a collection instance).
        if not instance.show_self and not instance.is_instance:
            continue
        obj = instance.object
        try:
            if obj.type in GEOMETRY_TYPES:
                exporter.geometry(instance)
            elif obj.type == "LIGHT":
                exporter.lamp(instance)
        except (native.SunlitError, ValueError) as error:
            raise ExportError("object '%s': %s" % (obj.name, error)) from error
    stats.seconds = time.perf_counter() - start
    return stats


# ---- the camera ----


def render_size(render):
    """The full image's (width, height) in pixels: resolution x percentage,
    as Blender's render pipeline rounds it (int truncation)."""
    scale = render.resolution_percentage / 100.0
    return (max(1, int(render.resolution_x * scale)),
            max(1, int(render.resolution_y * scale)))


def border_rect(render, width, height):
    """The border render's (x, y, w, h) in pixels of the full image, top-left
    origin (the library's), or None for the whole image. Blender's own
    rectangle: border.min/max x size, truncated (render_init_from_main),
    with y counted from the bottom."""
    if not render.use_border:
        return None
    x0, x1 = int(render.border_min_x * width), int(render.border_max_x * width)
    y0, y1 = int(render.border_min_y * height), int(render.border_max_y * height)
    x0, x1 = max(0, min(x0, width)), max(0, min(x1, width))
    y0, y1 = max(0, min(y0, height)), max(0, min(y1, height))
    if x1 - x0 < 1 or y1 - y0 < 1:
        return None
    if (x0, y0, x1, y1) == (0, 0, width, height):
        return None
    return (x0, height - y1, x1 - x0, y1 - y0)


def camera_params(camera_object, depsgraph=None):
    """native.camera_params of Blender's camera object (evaluated) with
    Blender's conventions (docs/rendering.md, "Camera"): lens, sensor fit
    and size, shift, clipping, orthographic scale, depth of field (f-stop,
    focus distance or focus object). Raises ExportError for what the
    library has no model of (panoramic cameras)."""
    cam = camera_object.data
    if cam.type == "PANO":
        raise ExportError("camera '%s' is panoramic: Sunlit renders perspective and "
                          "orthographic cameras only" % camera_object.name)
    matrix = _matrix(camera_object.matrix_world)
    fields = {"focal_length_mm": cam.lens, "sensor_width_mm": cam.sensor_width,
              "sensor_height_mm": cam.sensor_height, "shift_x": cam.shift_x,
              "shift_y": cam.shift_y, "clip_start": cam.clip_start,
              "clip_end": cam.clip_end, "ortho_scale": cam.ortho_scale}
    dof = cam.dof
    if dof.use_dof and cam.type == "PERSP":
        distance = dof.focus_distance
        if dof.focus_object is not None:
            target = dof.focus_object
            if depsgraph is not None:
                target = target.evaluated_get(depsgraph)
            # Blender focuses on the plane through the object's origin,
            # perpendicular to the view axis (distance along -Z).
            offset = np.array(target.matrix_world.translation) - matrix[:3, 3]
            axis = -matrix[:3, 2] / np.linalg.norm(matrix[:3, 2])
            distance = max(float(offset @ axis), 1e-6)
        fields["aperture_fstop"] = dof.aperture_fstop
        fields["focus_distance"] = distance
    else:
        fields["aperture_fstop"] = 0.0
    kind = "orthographic" if cam.type == "ORTHO" else "perspective"
    return native.camera_params(kind, matrix=matrix, sensor_fit=cam.sensor_fit.lower(),
                                **fields)
