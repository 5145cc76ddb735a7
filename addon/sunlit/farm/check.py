"""Inside Blender, before a farm job is queued: is the open .blend ready to
be rendered by nodes that see the same files, and the job's sun analysis.

    blender -b scene.blend --python-expr "... sunlit.farm.check.main([FOLDER])"

Checks, all of them, every problem reported (none stops the others):
  - the render engine is Sunlit;
  - the scene has a camera;
  - every panorama of the world's Environment Texture nodes is packed,
    generated, or a file found at the path the nodes will open
    (bpy.path.abspath: a '//' path is resolved against the .blend's
    folder, a linked data-block's against its library's);
  - every material of a rendered object: a TABULAR one has a BRDF file
    found the same way, and every image its nodes read is packed,
    generated or found.
When there is no problem, the world's sun is analysed once and saved to
FOLDER/analysis.json (sunlit.farm.analysis.prepare); a failure of the
analysis is a problem too.

Prints one line "SUNLIT_FARM_CHECK {json}": the scene's facts
(sunlit.farm.task.scene_facts), "problems" (list of text) and "analysis"
(the file's path, or null when the world has no panorama to share).

bpy is imported by the functions that run inside Blender only: the
submitting side reads LINE from here."""

import json
import os

LINE = "SUNLIT_FARM_CHECK "


def _where(path, library):
    """How a relative path was resolved, for a message."""
    import bpy

    if library is not None:
        return "relative to the library %s" % bpy.path.abspath(library.filepath)
    return "relative to the .blend's folder %s" % os.path.dirname(bpy.data.filepath)


def _file_problem(raw, library, what):
    """'' when the file `raw` (a Blender path) is found, else why not."""
    import bpy

    path = os.path.normpath(bpy.path.abspath(raw, library=library))
    if os.path.isfile(path):
        return ""
    how = " (%s, %s)" % (raw, _where(raw, library)) if raw.startswith("//") else ""
    if os.path.isdir(path):
        return "%s is a folder, not a file: %s%s" % (what, path, how)
    return "%s is not found at %s%s" % (what, path, how)


def _image_problem(image, what):
    if image is None or image.packed_file is not None or image.source != "FILE":
        return ""  # nothing, packed, generated: nothing to find on a node
    if not image.filepath:
        return "%s (image '%s') has no file path" % (what, image.name)
    return _file_problem(image.filepath, image.library, "%s (image '%s')" % (what, image.name))


def _node_images(tree, seen=None):
    """Images read by image nodes of a node tree and of its groups."""
    seen = set() if seen is None else seen
    if tree is None or tree.name in seen:
        return
    seen.add(tree.name)
    for node in tree.nodes:
        if node.type in ("TEX_IMAGE", "TEX_ENVIRONMENT") and node.image is not None:
            yield node.image
        elif node.type == "GROUP":
            yield from _node_images(node.node_tree, seen)


def _used_materials(scene):
    found = {}
    for obj in scene.objects:
        if obj.hide_render:
            continue
        for slot in getattr(obj, "material_slots", ()):
            if slot.material is not None:
                found[slot.material.name_full] = slot.material
    return list(found.values())


def problems(scene):
    from .. import compat

    found = []
    if scene.render.engine != "SUNLIT":
        found.append("scene '%s' renders with %s, not Sunlit (Render Properties > Render "
                     "Engine)" % (scene.name, scene.render.engine))
    if scene.camera is None:
        found.append("scene '%s' has no camera" % scene.name)
    world = scene.world
    if world is not None and compat.world_uses_nodes(world) and world.node_tree is not None:
        for node in world.node_tree.nodes:
            if node.type == "TEX_ENVIRONMENT":
                why = _image_problem(node.image, "the HDRI of world '%s'" % world.name)
                if why:
                    found.append(why)
    for material in _used_materials(scene):
        settings = getattr(material, "sunlit", None)
        if settings is not None and settings.kind == "TABULAR":
            what = "the BRDF file of material '%s'" % material.name
            if not settings.brdf_path:
                found.append("material '%s' is TABULAR but has no BRDF file" % material.name)
            else:
                why = _file_problem(settings.brdf_path, material.library, what)
                if why:
                    found.append(why)
        if material.node_tree is not None:
            for image in {i.name_full: i for i in _node_images(material.node_tree)}.values():
                why = _image_problem(image, "a texture of material '%s'" % material.name)
                if why:
                    found.append(why)
    return found


def main(argv):
    import bpy

    from .. import batch
    from . import analysis, task

    folder = argv[0]
    result = {"facts": None, "problems": [], "analysis": None}
    try:
        batch._ensure_engine()  # scene.sunlit, world.sunlit: the add-on's properties
        scene = bpy.context.scene
        result["facts"] = task.scene_facts(scene)
        result["problems"] = problems(scene)
        if not result["problems"]:
            try:
                result["analysis"] = analysis.prepare(folder, scene)
            except Exception as error:  # noqa: BLE001 - a problem to report, not a crash
                result["problems"].append("the sun analysis of world '%s' failed: %s"
                                          % (scene.world.name if scene.world else "?", error))
    except Exception as error:  # noqa: BLE001
        result["problems"].append("the add-on cannot read the scene: %s" % error)
    print(LINE + json.dumps(result), flush=True)
