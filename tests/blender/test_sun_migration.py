"""Run inside Blender: blender -b --factory-startup --python-exit-code 1 -P this
(or, for bpy 5.0, python this).

Files saved by the first add-on (0.1.0) kept the detection settings and the
last analysis on the scene (scene.sunlit); they now belong to the world
(world.sunlit). The load handler moves them:

- data/addon-0.1.0-settings.blend, saved by Blender 3.4.1 with add-on
  0.1.0 registered (T1 factor 50, T3 factor 2.5, radius 4, fill Zero, 120
  nits per unit, one analysed source 19.2 deg up; only the scene and its
  world, written by bpy.data.libraries.write, so no window or file browser
  state is in it), opens with those values in
  world.sunlit and none left on the scene (Blender 5.0 reads such a file's
  values twice, among the custom and the system properties: both go);
- saved again and reopened, the world keeps them, and a value changed
  afterwards is not overwritten by a second migration;
- the same fields written as ID properties by this Blender, and a scene
  without a world (nothing to move to, nothing breaks);
- disabling and enabling the add-on twice leaves one handler and no
  stale world.sunlit.
"""

import os
import sys
import tempfile

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sun_checks  # noqa: E402
from sunlit import compat  # noqa: E402

FIXTURE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data",
                       "addon-0.1.0-settings.blend")
OLD = {"t1_factor": 50.0, "t3_factor": 2.5, "radius_deg": 4.0, "fill": "ZERO",
       "nits_per_unit": 120.0}
OLD_NAMES = ("t1_factor", "t3_factor", "radius_deg", "fill", "nits_per_unit", "analysed_path",
             "source_count", "sun_elevation", "verdict")


def left_on_scene(scene):
    return sorted({name for group in compat.id_property_groups(scene, "sunlit")
                   for name in OLD_NAMES if name in group})


def moved(c, what, world):
    s = world.sunlit
    for name, value in OLD.items():
        got = getattr(s, name)
        ok = abs(got - value) < 1e-6 if isinstance(value, float) else got == value
        c.check("%s: %s = %r" % (what, name, value), ok, got)


def case_fixture(c):
    bpy.ops.wm.open_mainfile(filepath=FIXTURE)
    scene = bpy.context.scene
    c.check("fixture: saved by Blender 3.4", tuple(bpy.data.version[:2]) == (3, 4),
            bpy.data.version)
    moved(c, "fixture", scene.world)
    s = scene.world.sunlit
    c.check("fixture: the read-outs moved too", s.analysed_path == "//forest.exr"
            and s.source_count == 1 and abs(s.sun_elevation - 19.2) < 1e-5, s.analysed_path)
    c.check("fixture: the new settings keep their defaults",
            s.mode == "COMPENSATE" and s.extract and s.compensation_ratio == "IES")
    c.check("fixture: nothing left on the scene", not left_on_scene(scene),
            left_on_scene(scene))

    folder = tempfile.mkdtemp()
    path = os.path.join(folder, "migrated.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    moved(c, "saved and reopened", bpy.context.scene.world)
    bpy.context.scene.world.sunlit.t1_factor = 70.0
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    c.check("a value changed after the migration stays",
            abs(bpy.context.scene.world.sunlit.t1_factor - 70.0) < 1e-6,
            bpy.context.scene.world.sunlit.t1_factor)


def case_id_properties(c):
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.world = bpy.data.worlds.new("old")
    name = scene.name
    scene["sunlit"] = {"t1_factor": 50.0, "t3_factor": 2.5, "radius_deg": 4.0, "fill": 0,
                       "nits_per_unit": 120.0, "verdict": "visible_sun"}
    other = bpy.data.scenes.new("no world")
    other.world = None
    other["sunlit"] = {"t1_factor": 10.0}
    folder = tempfile.mkdtemp()
    path = os.path.join(folder, "ids.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    scene = bpy.data.scenes[name]
    moved(c, "ID properties", scene.world)
    c.check("ID properties: the verdict moved", scene.world.sunlit.verdict == "visible_sun")
    c.check("ID properties: nothing left on the scene", not left_on_scene(scene))
    lonely = bpy.data.scenes["no world"]
    c.check("a scene without a world loads, its fields kept for later",
            lonely.world is None and "t1_factor" in left_on_scene(lonely))


def case_reregister(c):
    """Disable and enable twice: World.sunlit and the handler come and go
    cleanly (a second handler would migrate twice; a stale one would run
    with the add-on off)."""
    from sunlit.sun import properties

    for round_ in (1, 2):
        sun_checks.sunlit.unregister()
        c.check("off %d: no world.sunlit" % round_, not hasattr(bpy.types.World, "sunlit"))
        c.check("off %d: no load handler" % round_,
                properties.load_post not in bpy.app.handlers.load_post)
        sun_checks.sunlit.register()
        c.check("on %d: world.sunlit" % round_, hasattr(bpy.context.scene.world, "sunlit")
                or bpy.context.scene.world is None)
        c.check("on %d: one load handler" % round_,
                bpy.app.handlers.load_post[:].count(properties.load_post) == 1)


if __name__ == "__main__":
    sun_checks.Checks("sun migration").run(case_fixture, case_id_properties, case_reregister)
