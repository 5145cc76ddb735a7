"""Whole-file writes for the farm's records (job.json, slurm.json, state,
summary, analysis, the survey's files).

A farm folder is read by other machines while tasks write to it, so no
reader may see half a file: each is written under a temporary name in the
same folder (the process id in it, so two writers never share one) and
renamed over the target, which POSIX rename(2) makes atomic on one file
system. A failed write leaves the old file, if any, and no temporary.
Imports no bpy.
"""
import json
import os


def write_text(path, text):
    """Write `text` to `path` whole, or leave `path` as it was."""
    partial = "%s.partial-%d" % (path, os.getpid())
    try:
        with open(partial, "w") as f:
            f.write(text)
        os.replace(partial, path)
    finally:
        if os.path.lexists(partial):
            os.unlink(partial)
    return path


def write_json(path, value, indent=1):
    """`value` as JSON (a trailing newline) to `path`, whole. indent=None
    writes it on one line without spaces."""
    separators = (",", ":") if indent is None else None
    return write_text(path, json.dumps(value, indent=indent, separators=separators) + "\n")
