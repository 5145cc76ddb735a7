"""Wall time of the HDRI library survey through the local runner (the
figures of docs/farm.md, "HDRI library survey"):

    SUNLIT_CLI=build/sunlit /usr/bin/python3 bench/farm_survey.py [FOLDER] [REPEATS]

FOLDER defaults to Blender's studio-light worlds (Debian's blender-data).
For --jobs 1 and 2 it runs `python3 -m sunlit.farm analyze FOLDER --local`
REPEATS times (default 3) into a fresh folder, and once more into the same
folder (every map whole: the cost of a rerun that skips them all); then
`sunlit analyze --json` on all the maps in one process, which is what the
survey costs without one process per map. Prints one Markdown row per
case with the median wall time (s) and the range."""

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
ADDON = os.path.join(ROOT, "addon")
sys.path.insert(0, ADDON)
from sunlit.farm import survey  # noqa: E402

WORLDS = "/usr/share/blender/datafiles/studiolights/world"


def wall(argv, env):
    start = time.monotonic()
    process = subprocess.run(argv, capture_output=True, text=True, env=env)
    seconds = time.monotonic() - start
    # A map that fails exits 1 and is still a survey; anything else is not.
    if process.returncode not in (0, 1):
        raise SystemExit("%s failed (%d):\n%s" % (" ".join(argv), process.returncode,
                                                  process.stderr))
    return seconds


def row(name, times):
    print("| %s | %.2f | %.2f–%.2f |" % (name, statistics.median(times), min(times),
                                         max(times)), flush=True)


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else WORLDS
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    cli = survey.find_cli()
    env = dict(os.environ, PYTHONPATH=ADDON, SUNLIT_CLI=cli)
    maps = survey.find_maps(folder, os.path.join(tempfile.gettempdir(), "none"))
    print("%d maps under %s; %s" % (len(maps), folder, cli))
    print("| case | median wall s | range s |\n|---|---|---|")
    for jobs in (1, 2):
        fresh, rerun = [], []
        for _ in range(repeats):
            out = tempfile.mkdtemp(prefix="sunlit-survey-bench-")
            try:
                command = [sys.executable, "-m", "sunlit.farm", "analyze", folder, "--out", out,
                           "--local", "--jobs", str(jobs)]
                fresh.append(wall(command, env))
                rerun.append(wall(command, env))
            finally:
                shutil.rmtree(out)
        row("survey, --jobs %d, fresh" % jobs, fresh)
        row("survey, --jobs %d, rerun (all whole)" % jobs, rerun)
    one = [wall([cli, "analyze", "--json"] + [os.path.join(folder, m) for m in maps], env)
           for _ in range(repeats)]
    row("`sunlit analyze --json` on all %d maps in one process (no overlays)" % len(maps), one)


if __name__ == "__main__":
    main()
