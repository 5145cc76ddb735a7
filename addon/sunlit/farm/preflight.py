"""What `sunlit farm submit` (and `plan`) checks before anything else,
in seconds and without starting Blender: that every program and folder
the tasks will need is there (docs/farm.md, "What submit does").

- Blender (--blender): an executable file, given by its path or found on
  PATH;
- the add-on: its folder holds the sunlit package and sunlit/farm, which
  every task's PYTHONPATH names;
- the Sunlit library, found as the add-on's binding finds it
  (sunlit.farm.programs);
- the `sunlit` executable, which checks and merges the tiles: found, and
  it answers `sunlit farm merge --help` (an older build has no merge);
- the interpreter the tasks run (--python): it starts and imports the
  task's and the finishing job's modules from the add-on's folder, as a
  node will, with nothing but the standard library;
- the output folder DIR: an existing folder that this user may write to,
  or a folder that can be made in an existing, writable parent (it is not
  made here: a refused job leaves nothing behind);
- storage the nodes share, as far as one machine can tell: on a cluster
  of more than one node (sinfo), DIR and the .blend must not lie in a
  folder that every machine has its own of (/tmp, /var/tmp, /dev/shm,
  /run) nor on a memory file system (tmpfs, ramfs), which no other
  machine sees. Whether an NFS or other network mount is the same one on
  every node cannot be told from here.

Each check returns the problems it found as sentences naming the program
or folder; problems() gathers them all. No bpy and no numpy here."""

import os
import shutil
import subprocess

from . import programs

# Folders that each machine has its own of (the Filesystem Hierarchy
# Standard 3.0, sections 3.15 /run, 3.18 /tmp, 5.15 /var/tmp; /dev/shm is
# POSIX shared memory on Linux): a job there is invisible to other nodes.
NODE_LOCAL_FOLDERS = ("/tmp", "/var/tmp", "/dev/shm", "/run")
# File systems held in one machine's memory (Linux's tmpfs and ramfs).
MEMORY_FILE_SYSTEMS = ("tmpfs", "ramfs")
# A program that starts and answers at once; more means it hangs.
ANSWER_TIMEOUT_S = 30
# What the interpreter must import, as a task and the finishing job do.
TASK_MODULES = "import sunlit.farm.worker, sunlit.farm.summary, sunlit.farm.merge"


def _answers(argv, env=None):
    """'' when `argv` runs and exits 0, else what went wrong."""
    try:
        process = subprocess.run(argv, capture_output=True, text=True,
                                 stdin=subprocess.DEVNULL, env=env, timeout=ANSWER_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return "no answer within %d s" % ANSWER_TIMEOUT_S
    except OSError as error:
        return str(error)
    if process.returncode != 0:
        text = (process.stderr or process.stdout).strip().splitlines()
        return "exit %d: %s" % (process.returncode, text[-1] if text else "no output")
    return ""


def find_program(program):
    """The absolute path of `program` (a path, or a name on PATH), or None."""
    if os.sep in program:
        return os.path.abspath(program) if programs.is_program(program) else None
    found = shutil.which(program)
    return os.path.abspath(found) if found else None


def check_blender(blender):
    if not find_program(blender):
        return ["Blender: %s is not %s (--blender: a Blender executable or a Python with "
                "the bpy module, at the same path on every node)"
                % (blender, "an executable file" if os.sep in blender else "found on PATH")]
    return []


def check_addon():
    needed = [os.path.join(programs.PACKAGE, "__init__.py"),
              os.path.join(programs.PACKAGE, "farm", "__main__.py")]
    missing = [p for p in needed if not os.path.isfile(p)]
    if missing:
        return ["the add-on: %s missing (the tasks' PYTHONPATH is %s)"
                % (", ".join(missing), programs.ADDON)]
    return []


def check_library():
    try:
        programs.library_path()
    except programs.NotFound as error:
        return ["the Sunlit library: %s" % error]
    return []


def check_cli():
    try:
        cli = programs.find_cli()
    except programs.NotFound as error:
        return ["the tile merge: %s" % error]
    why = _answers([cli, "farm", "merge", "--help"])
    if why:
        return ["the tile merge: %s farm merge does not answer (%s); a build older than the "
                "merge in the executable?" % (cli, why)]
    return []


def check_python(python):
    found = find_program(python)
    if not found:
        return ["the tasks' Python: %s is not %s (--python)"
                % (python, "an executable file" if os.sep in python else "found on PATH")]
    env = dict(os.environ, PYTHONPATH=programs.ADDON)
    why = _answers([found, "-c", TASK_MODULES], env=env)
    if why:
        return ["the tasks' Python: %s cannot run the farm's task (%s: %s)"
                % (python, TASK_MODULES, why)]
    return []


def nearest_existing(folder):
    while not os.path.exists(folder):
        parent = os.path.dirname(folder)
        if parent == folder:
            break
        folder = parent
    return folder


def check_folder(folder):
    folder = os.path.abspath(folder)
    if os.path.exists(folder):
        if not os.path.isdir(folder):
            return ["the output folder: %s is not a folder" % folder]
        if not os.access(folder, os.W_OK | os.X_OK):
            return ["the output folder: %s is not writable by this user" % folder]
        return []
    parent = nearest_existing(os.path.dirname(folder))
    if not os.path.isdir(parent):
        return ["the output folder: %s cannot be made (%s is not a folder)" % (folder, parent)]
    if not os.access(parent, os.W_OK | os.X_OK):
        return ["the output folder: %s cannot be made (%s is not writable by this user)"
                % (folder, parent)]
    return []


def mount_of(path, mountinfo="/proc/self/mountinfo"):
    """(mount point, file system type) of the mount holding `path`, or
    None when the mount table cannot be read (proc(5), /proc/pid/mountinfo:
    field 5 the mount point, after ' - ' the type)."""
    path = os.path.realpath(nearest_existing(os.path.abspath(path)))
    best = None
    try:
        with open(mountinfo) as f:
            lines = f.read().splitlines()
    except OSError:
        return None
    for line in lines:
        head, _, tail = line.partition(" - ")
        fields, kind = head.split(), tail.split()[:1]
        if len(fields) < 5 or not kind:
            continue
        point = fields[4].replace("\\040", " ")
        inside = path == point or path.startswith(point.rstrip("/") + "/")
        if inside and (best is None or len(point) >= len(best[0])):
            best = (point, kind[0])
    return best


def node_local(path):
    """Why `path` is seen by this machine only ('' when nothing says so)."""
    real = os.path.realpath(nearest_existing(os.path.abspath(path)))
    for folder in NODE_LOCAL_FOLDERS:
        if real == folder or real.startswith(folder + "/"):
            return "%s is under %s, which every machine has its own of" % (path, folder)
    mount = mount_of(path)
    if mount and mount[1] in MEMORY_FILE_SYSTEMS:
        return "%s is on %s, a %s in this machine's memory" % (path, mount[0], mount[1])
    return ""


def check_shared(folder, blend, nodes):
    """On a cluster of more than one node, DIR and the .blend on storage
    the other nodes can see."""
    if nodes is None or len(nodes) <= 1:
        return []
    found = []
    for what, path in (("the output folder", folder), ("the .blend", blend)):
        why = node_local(path)
        if why:
            found.append("%s: %s; the cluster has %d nodes (%s), which must see it at the "
                         "same path: use shared storage" % (what, why, len(nodes),
                                                           ", ".join(sorted(nodes)[:4])
                                                           + (", ..." if len(nodes) > 4
                                                              else "")))
    return found


def slurm_nodes(env=None):
    """The cluster's node names (sinfo), or None when sinfo cannot say."""
    try:
        process = subprocess.run(["sinfo", "--noheader", "--Node", "--format=%N"],
                                 capture_output=True, text=True, stdin=subprocess.DEVNULL,
                                 env=env, timeout=ANSWER_TIMEOUT_S)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if process.returncode != 0:
        return None
    return sorted(set(process.stdout.split()))


def problems(blender, python, folder, blend, nodes=None):
    """Every problem found, in the order of the list above."""
    return (check_blender(blender) + check_addon() + check_library() + check_cli()
            + check_python(python) + check_folder(folder) + check_shared(folder, blend, nodes))
