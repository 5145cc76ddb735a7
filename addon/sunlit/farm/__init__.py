"""Render farm jobs (docs/farm.md): a job description and its tasks
(plan), one task inside Blender (task), the merge of a tiled still
(merge), the sun analysis shared by the tasks (analysis) and a runner that
renders the tasks one after another on this machine (local).

plan and merge import no bpy: they run in any Python 3 with numpy (and
OpenImageIO for merge)."""
