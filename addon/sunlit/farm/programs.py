"""Where the farm finds what its tasks run besides Python: the add-on's
folder, the `sunlit` executable (its `sunlit farm merge` checks and merges
the tiles) and the Sunlit library (the Blenders load it).

The `sunlit` program is, in order: the one the job was planned with
(job.json's "sunlit", an absolute path, so that the nodes run the very
program that submit checked); $SUNLIT_CLI (`sunlit farm` sets it to
itself); `sunlit` on PATH; the source tree's build/sunlit. The library is
looked up as the add-on's binding looks it up (sunlit/native.py, which
needs numpy and so is not imported here): $SUNLIT_LIBRARY, else
lib/libsunlit.so of the add-on, else build/libsunlit.so of the source
tree.

No bpy and no numpy here: the standard library only."""

import os
import shutil

ADDON = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PACKAGE = os.path.join(ADDON, "sunlit")
SOURCE_TREE_BUILD = os.path.normpath(os.path.join(ADDON, "..", "build"))


class NotFound(RuntimeError):
    """A program or file the farm needs is missing; the message says where
    it was looked for and how to provide it."""


def is_program(path):
    return bool(path) and os.path.isfile(path) and os.access(path, os.X_OK)


def find_cli(job=None):
    """The absolute path of the `sunlit` program; raises NotFound."""
    recorded = (job or {}).get("sunlit")
    if recorded:
        if is_program(recorded):
            return recorded
        raise NotFound("the job's sunlit program %s is not an executable file here (the "
                       "nodes must see it at the path it was submitted with)" % recorded)
    explicit = os.environ.get("SUNLIT_CLI")
    if explicit:
        if not is_program(explicit):
            raise NotFound("SUNLIT_CLI=%s is not an executable file" % explicit)
        return os.path.abspath(explicit)
    on_path = shutil.which("sunlit")
    if on_path:
        return os.path.abspath(on_path)
    built = os.path.join(SOURCE_TREE_BUILD, "sunlit")
    if is_program(built):
        return built
    raise NotFound("the sunlit program was not found (SUNLIT_CLI is not set, no sunlit on "
                   "PATH, no %s); build it with ./build.sh or set SUNLIT_CLI" % built)


def library_path():
    """The Sunlit library the Blenders will load; raises NotFound."""
    explicit = os.environ.get("SUNLIT_LIBRARY")
    if explicit:
        if not os.path.isfile(explicit):
            raise NotFound("SUNLIT_LIBRARY=%s is not a file" % explicit)
        return os.path.abspath(explicit)
    candidates = [os.path.join(PACKAGE, "lib", "libsunlit.so"),
                  os.path.join(SOURCE_TREE_BUILD, "libsunlit.so")]
    for candidate in candidates:
        if os.path.isfile(candidate):
            return candidate
    raise NotFound("libsunlit.so not found (SUNLIT_LIBRARY is not set; looked in %s); build "
                   "it with ./build.sh or set SUNLIT_LIBRARY" % ", ".join(candidates))
