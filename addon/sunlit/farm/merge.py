"""Check and assemble a job's tiles through the `sunlit` executable's
`sunlit farm merge` (native/cli/farm_merge.cpp, OpenImageIO inside it), so
that the farm needs no Python image module: every tile's rectangle from
its file (the full image size, as a border render writes it) into one EXR
of float pixels and an sRGB PNG beside it, each written under a temporary
name in the same folder, then renamed.

    python3 -m sunlit.farm.merge DIR        (every tiled frame of the job)

The program is found by sunlit.farm.programs (the job's, $SUNLIT_CLI,
PATH, the source tree's build). No bpy and no numpy here: the standard
library only."""

import json
import os
import subprocess
import sys

from . import plan, programs

# Files per `sunlit farm merge --check` run: far under any system's
# argument-length limit (Linux: 2 MiB for the whole argv) for long paths.
CHECK_BATCH = 256


class MergeError(RuntimeError):
    """Tiles missing, unreadable or of the wrong size, or the program that
    checks and merges them missing or failing; the message names each."""


def _run(job, arguments):
    """(exit status, stdout, stderr) of `sunlit farm merge ARGUMENTS`."""
    try:
        program = programs.find_cli(job)
    except programs.NotFound as error:
        raise MergeError("the tile check and merge: %s" % error) from None
    try:
        process = subprocess.run([program, "farm", "merge"] + list(arguments),
                                 capture_output=True, text=True, stdin=subprocess.DEVNULL)
    except OSError as error:
        raise MergeError("cannot run %s farm merge: %s" % (program, error)) from None
    return process.returncode, process.stdout, process.stderr


def _message(stderr, status):
    """The program's message without its name in front."""
    lines = [line for line in stderr.strip().splitlines() if line.strip()]
    text = lines[-1] if lines else "exit %d" % status
    prefix = "sunlit farm merge: "
    return text[len(prefix):] if text.startswith(prefix) else text


def problems(paths, width, height, job=None):
    """For each path, why it is not a whole image of width x height ('' when
    it is); the messages name the file."""
    paths = [str(p) for p in paths]
    found = []
    for start in range(0, len(paths), CHECK_BATCH):
        batch = paths[start:start + CHECK_BATCH]
        status, out, err = _run(job, ["--size", "%dx%d" % (width, height), "--check"] + batch)
        try:
            answer = json.loads(out) if status in (0, 1) else None
        except ValueError:
            answer = None
        if not isinstance(answer, list) or len(answer) != len(batch):
            raise MergeError("the tile check failed (exit %d): %s" % (status,
                                                                     _message(err, status)))
        found += [str(a) for a in answer]
    return found


def problem(path, width, height, job=None):
    """Why a tile file is not usable ('' when it is)."""
    return problems([path], width, height, job)[0]


def merge_frame(job, items, path):
    """Merge tile tasks [{"rect", "output"}, ...] into `path` (EXR) and its
    PNG; raises MergeError naming every missing or unusable tile."""
    arguments = ["--size", "%dx%d" % (job["width"], job["height"]), "--out", path]
    for task in items:
        arguments += ["--tile"] + [str(v) for v in task["rect"]] + [task["output"]]
    status, _, err = _run(job, arguments)
    if status != 0:
        raise MergeError(_message(err, status))
    return path


def merge_job(job, out=sys.stdout):
    """Merge every tiled frame of the job; returns the paths written."""
    written = []
    for frame, items, path in plan.merges(job):
        written.append(merge_frame(job, items, path))
        print("sunlit.farm: merged %d tiles of frame %d -> %s" % (len(items), frame, path),
              file=out, flush=True)
    return written


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1 or argv[0].startswith("-"):
        print("usage: python3 -m sunlit.farm.merge DIR", file=sys.stderr)
        return 2
    try:
        merge_job(plan.read(os.path.abspath(argv[0])))
    except (MergeError, OSError, ValueError) as error:
        print("sunlit.farm.merge: %s" % error, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
