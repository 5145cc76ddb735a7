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
- the Ratio's default changed from IES to Fitted sky: a world saved
  before that kept the default (no ratio stored) reads IES, one with a
  ratio chosen keeps it, and a file saved now keeps Fitted sky;
- disabling and enabling the add-on twice leaves one handler of each
  kind and no stale world.sunlit.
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
    c.check("fixture: the new settings keep their defaults (the Ratio its time's, IES)",
            s.mode == "COMPENSATE" and s.extract and s.compensation_ratio == "IES"
            and not s.force_correction)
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


def _reopened_ratio(path, world_name):
    bpy.ops.wm.open_mainfile(filepath=path)
    return bpy.data.worlds[world_name].sunlit.compensation_ratio


def case_ratio_default(c):
    """The Ratio's default was IES and is now Fitted sky. Blender stores a
    property only once it is set, so a world saved before that kept the
    default has settings but no stored ratio: it must still read IES, while
    a file saved now keeps Fitted sky. Such an earlier file is made here by
    saving without the add-on's save handler (the earlier add-on had
    none)."""
    from sunlit.sun import properties

    folder = tempfile.mkdtemp()
    bpy.ops.wm.read_homefile(use_empty=True)
    kept = bpy.data.worlds.new("kept default")
    kept.sunlit.t1_factor = 40.0  # settings, the ratio never set
    chosen = bpy.data.worlds.new("chosen 4")
    chosen.sunlit.compensation_ratio = "FIXED_4"
    untouched = bpy.data.worlds.new("untouched")  # no Sunlit settings at all
    for w in (kept, chosen, untouched):
        w.use_fake_user = True
    c.check("the ratio of a world whose default was kept is not stored",
            not any("compensation_ratio" in g for g in compat.id_property_groups(kept, "sunlit")))
    old = os.path.join(folder, "before-fitted-sky.blend")
    bpy.app.handlers.save_pre.remove(properties.save_pre)
    try:
        bpy.ops.wm.save_as_mainfile(filepath=old)
    finally:
        bpy.app.handlers.save_pre.append(properties.save_pre)
    c.check("an earlier file's world with the default kept reads IES",
            _reopened_ratio(old, "kept default") == "IES")
    c.check("... a ratio chosen then stays (Fixed 4:1)",
            bpy.data.worlds["chosen 4"].sunlit.compensation_ratio == "FIXED_4")
    c.check("... a world Sunlit never touched takes the new default",
            bpy.data.worlds["untouched"].sunlit.compensation_ratio == "FITTED")
    resaved = os.path.join(folder, "resaved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=resaved)
    c.check("saved again and reopened, it still reads IES",
            _reopened_ratio(resaved, "kept default") == "IES")

    bpy.ops.wm.read_homefile(use_empty=True)
    fresh = bpy.data.worlds.new("fresh")
    fresh.use_fake_user = True
    fresh.sunlit.t1_factor = 40.0
    new = os.path.join(folder, "new.blend")
    bpy.ops.wm.save_as_mainfile(filepath=new)
    c.check("a file saved now keeps the default Fitted sky", _reopened_ratio(new, "fresh")
            == "FITTED")
    bpy.ops.wm.save_as_mainfile(filepath=new)
    c.check("... saved and reopened once more", _reopened_ratio(new, "fresh") == "FITTED")


def case_reregister(c):
    """Disable and enable twice: World.sunlit and the handler come and go
    cleanly (a second handler would migrate twice; a stale one would run
    with the add-on off)."""
    from sunlit.sun import properties

    for round_ in (1, 2):
        sun_checks.sunlit.unregister()
        c.check("off %d: no world.sunlit" % round_, not hasattr(bpy.types.World, "sunlit"))
        c.check("off %d: no load or save handler" % round_,
                properties.load_post not in bpy.app.handlers.load_post
                and properties.save_pre not in bpy.app.handlers.save_pre)
        sun_checks.sunlit.register()
        c.check("on %d: world.sunlit" % round_, hasattr(bpy.context.scene.world, "sunlit")
                or bpy.context.scene.world is None)
        c.check("on %d: one load handler" % round_,
                bpy.app.handlers.load_post[:].count(properties.load_post) == 1)
        c.check("on %d: one save handler" % round_,
                bpy.app.handlers.save_pre[:].count(properties.save_pre) == 1)


if __name__ == "__main__":
    sun_checks.Checks("sun migration").run(case_fixture, case_id_properties, case_ratio_default,
                                           case_reregister)
