"""Render farm jobs (docs/farm.md): a job description and its tasks
(plan), one task inside Blender (task), the merge of a tiled still
(merge), the sun analysis shared by the tasks (analysis) and a runner that
renders the tasks one after another on this machine (local).

Everything but task, check and analysis (which run inside Blender) needs
only the standard library: the tiles are checked and merged by the
`sunlit` executable (`sunlit farm merge`), so a node's Python needs no
image or array module."""
