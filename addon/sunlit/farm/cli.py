"""`python3 -m sunlit.farm COMMAND ...` (and `sunlit farm COMMAND ...`,
which hands over to it): the farm's subcommands.

COMMANDS maps each name to (module, function, summary); the function
takes the arguments after the name and returns the exit status. A module
is imported only when its command runs, so that `task` on a node does
not need what `submit` needs. Another part of the farm joins the table
with register().

Exit status of every command: 0 success, 1 a job or file failed, 2 a
usage error or a scene that cannot be submitted.

No bpy here."""

import importlib
import sys

COMMANDS = {
    "submit": ("sunlit.farm.submit", "submit_main",
               "check a .blend, then render it on Slurm: a job array and a merge"),
    "status": ("sunlit.farm.submit", "status_main",
               "the state of a job, known by its output folder"),
    "cancel": ("sunlit.farm.submit", "cancel_main",
               "cancel a job's array and merge, known by its output folder"),
    "plan": ("sunlit.farm.submit", "plan_main",
             "check a .blend and write its job for another farm manager"),
    "task": ("sunlit.farm.worker", "main",
             "run one task of a job (what each array element runs; any farm manager)"),
    "finish": ("sunlit.farm.summary", "main",
               "merge a job's tiles and write its summary (the dependent job)"),
    "local": ("sunlit.farm.local", "main",
              "run a whole job on this machine, its tasks one after another"),
    "merge": ("sunlit.farm.merge", "main", "merge a job's tiles only"),
    "analyze": ("sunlit.farm.survey", "analyze_main",
                "survey an HDRI library: sunlit analyze on every panorama of a folder"),
    "analyze-task": ("sunlit.farm.survey", "task_main",
                     "analyse one map of a survey (what each array element runs)"),
    "analyze-gather": ("sunlit.farm.survey", "gather_main",
                       "gather a survey's survey.jsonl and survey.md (the job after it)"),
}


def register(name, module, function, summary):
    """Add a subcommand (for instance the HDRI survey's)."""
    COMMANDS[name] = (module, function, summary)


def usage(stream):
    stream.write("usage: sunlit farm COMMAND [options]  (sunlit farm COMMAND --help for each)\n\n")
    for name, (_, _, summary) in COMMANDS.items():
        stream.write("  %-14s %s\n" % (name, summary))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv:
        usage(sys.stderr)
        return 2
    if argv[0] in ("-h", "--help"):
        usage(sys.stdout)
        return 0
    entry = COMMANDS.get(argv[0])
    if entry is None:
        sys.stderr.write("sunlit farm: unknown command '%s'\n\n" % argv[0])
        usage(sys.stderr)
        return 2
    module, function, _ = entry
    status = getattr(importlib.import_module(module), function)(argv[1:])
    return 0 if status is None else int(status)
