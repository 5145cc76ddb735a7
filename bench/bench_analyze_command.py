"""The whole `sunlit analyze` command on an 8192 x 4096 map against a bare
OpenImageIO read of the same file, in one run: wall time as a ratio (median
of several runs, each in its own process) and the peak resident memory of
each process as a multiple of the map's pixels (W x H x 3 x 4 bytes).

    SUNLIT_CLI=build/sunlit /usr/bin/python3 bench/bench_analyze_command.py [--runs N]
        [--width W] [--keep FILE]

The bare read is what a Python user of OpenImageIO does,
ImageBuf(f).read(force=True), timed two ways: inside its process (the read
alone) and as a whole process (interpreter start and import included), the
second being like for like with a command. Goals (issue 7): the command's
wall time <= 1.1 x the bare read, its peak RSS <= 1.25 x the map. It also
prints what the start of every `sunlit` process costs (`sunlit --version`,
and the analysis of a 4 x 2 map), wall and CPU seconds.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

BARE_READ = r"""
import sys, time
import OpenImageIO as oiio
start = time.perf_counter()
buf = oiio.ImageBuf(sys.argv[1])
ok = buf.read(force=True)
elapsed = time.perf_counter() - start
if not ok:
    sys.exit("read failed: " + buf.geterror())
print(elapsed)
"""


WRITE_MAP = r"""
import sys
import numpy as np
import OpenImageIO as oiio
path, width = sys.argv[1], int(sys.argv[2])
height = width // 2
rng = np.random.default_rng(1)
rows = np.linspace(1.5, 0.5, height, dtype=np.float32)[:, None, None]
pixels = np.empty((height, width, 3), np.float32)
pixels[:] = rows
pixels *= 1.0 + 0.05 * rng.random((height, width, 1), dtype=np.float32)
sun_y, sun_x = height // 4, width // 3
r = max(1, width // 2700)  # about the sun's 0.53 degrees
pixels[sun_y - r:sun_y + r + 1, sun_x - r:sun_x + r + 1] = 5e4
spec = oiio.ImageSpec(width, height, 3, "float")
spec.attribute("compression", "zip")
out = oiio.ImageOutput.create(path)
if not out or not out.open(path, spec):
    sys.exit("cannot write " + path + ": " + oiio.geterror())
out.write_image(pixels)
out.close()
"""


def write_map(path, width):
    """A clear sky of about 1 with a small sun of 5e4, float RGB, ZIP (what
    sunlit writes and renderers commonly produce). A child writes it so that
    this process stays small: Linux counts a parent's resident size at fork
    time in its child's ru_maxrss."""
    subprocess.run([sys.executable, "-c", WRITE_MAP, path, str(width)], check=True)
    return width * (width // 2) * 3 * 4


IN_MEMORY = r"""
import sys, time
sys.path.insert(0, sys.argv[2])
from sunlit import native
native.library()
t0 = time.perf_counter()
image = native.Image.load(sys.argv[1])
t1 = time.perf_counter()
extraction = native.detect(image)
t2 = time.perf_counter()
native.analyze(image, extraction)
t3 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2)
"""


def run_measured(argv, cpu=None):
    """Run argv; return (wall seconds, peak RSS bytes, stdout). With a list
    `cpu`, append the child's CPU seconds (user + system) to it: on a shared
    machine they move less than wall time does."""
    start = time.perf_counter()
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    # wait4 gives this child's own rusage (RUSAGE_CHILDREN would be the
    # largest of all children so far).
    out = process.stdout.read()
    err = process.stderr.read()
    _, status, usage = os.wait4(process.pid, 0)
    wall = time.perf_counter() - start
    process.returncode = os.waitstatus_to_exitcode(status)
    if cpu is not None:
        cpu.append(usage.ru_utime + usage.ru_stime)
    if process.returncode != 0:
        sys.exit("%s failed (%d): %s" % (argv[0], process.returncode, err.decode()))
    return wall, usage.ru_maxrss * 1024, out.decode()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--width", type=int, default=8192)
    parser.add_argument("--keep", help="write the map here and keep it")
    args = parser.parse_args()
    cli = os.environ.get("SUNLIT_CLI") or os.path.join(
        os.path.dirname(__file__), "..", "build", "sunlit")

    folder = tempfile.mkdtemp(prefix="sunlit-bench-")
    path = args.keep or os.path.join(folder, "map.exr")
    map_bytes = write_map(path, args.width)
    python = sys.executable

    addon = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "addon")
    # What each process holds before any pixel: Debian's OpenImageIO pulls in
    # some 260 shared libraries (codecs, GDAL, OpenVDB, ...), whose pages
    # count in every RSS below. A 4 x 2 map stands for "no pixels".
    tiny = os.path.join(folder, "tiny.exr")
    write_map(tiny, 4)
    _, cli_base, _ = run_measured([cli, "analyze", tiny])
    _, python_base, _ = run_measured([python, "-c", BARE_READ, tiny])
    # The start of every `sunlit` process: the dynamic loader binds those
    # libraries' symbols (most of Debian's are linked to bind all of them at
    # load), before any of Sunlit's work; `--version` does nothing else, the
    # 4 x 2 map's analysis little more.
    start_wall, start_cpu, tiny_wall, tiny_cpu = [], [], [], []
    for _ in range(args.runs):
        start_wall.append(run_measured([cli, "--version"], start_cpu)[0])
        tiny_wall.append(run_measured([cli, "analyze", tiny], tiny_cpu)[0])
    os.remove(tiny)

    # One untimed pass of each so that both find the file in the page cache.
    run_measured([python, "-c", BARE_READ, path])
    run_measured([cli, "analyze", path])
    read_inside, read_process, read_rss = [], [], []
    command, command_rss = [], []
    read_cpu, command_cpu = [], []
    for _ in range(args.runs):  # interleaved: both see the same machine state
        wall, rss, out = run_measured([python, "-c", BARE_READ, path], read_cpu)
        read_inside.append(float(out))
        read_process.append(wall)
        read_rss.append(rss)
        wall, rss, _ = run_measured([cli, "analyze", path], command_cpu)
        command.append(wall)
        command_rss.append(rss)
    # The same steps in memory, through the library (sunlit_image_load,
    # sunlit_detect, sunlit_analyze), for where the time goes.
    steps = []
    if os.environ.get("SUNLIT_LIBRARY"):
        for _ in range(args.runs):
            _, _, out = run_measured([python, "-c", IN_MEMORY, path, addon])
            steps.append([float(x) for x in out.split()])

    m = statistics.median
    width, height = args.width, args.width // 2
    print("map %d x %d float RGB, %.0f MiB in memory, %.0f MiB on disk (ZIP); median of %d"
          % (width, height, map_bytes / 2**20, os.path.getsize(path) / 2**20, args.runs))
    print("bare read ImageBuf.read(force=True), in process: %.3f s" % m(read_inside))
    print("bare read, whole python process:               %.3f s, peak RSS %.0f MiB (%.3f x map)"
          % (m(read_process), m(read_rss) / 2**20, m(read_rss) / map_bytes))
    print("sunlit analyze, whole command:                 %.3f s, peak RSS %.0f MiB (%.3f x map)"
          % (m(command), m(command_rss) / 2**20, m(command_rss) / map_bytes))
    print("ratio command / bare read in process: %.3f" % (m(command) / m(read_inside)))
    print("ratio command / bare read process:    %.3f" % (m(command) / m(read_process)))
    print("CPU time (user + system): bare-read process %.3f s, command %.3f s, ratio %.3f"
          % (m(read_cpu), m(command_cpu), m(command_cpu) / m(read_cpu)))
    print("start of a sunlit process: --version %.3f s (CPU %.3f s); analyze of a 4 x 2 map"
          " %.3f s (CPU %.3f s)" % (m(start_wall), m(start_cpu), m(tiny_wall), m(tiny_cpu)))
    print("peak RSS above the process's own baseline (libraries, no pixels):")
    print("  bare read: %.0f MiB baseline, %.3f x map above it"
          % (python_base / 2**20, (m(read_rss) - python_base) / map_bytes))
    print("  command:   %.0f MiB baseline, %.3f x map above it"
          % (cli_base / 2**20, (m(command_rss) - cli_base) / map_bytes))
    if steps:
        load, detect, analyze = (m(column) for column in zip(*steps))
        print("in memory: sunlit_image_load %.3f s (%.3f x the bare read), sunlit_detect %.3f s,"
              " sunlit_analyze %.3f s" % (load, load / m(read_inside), detect, analyze))
    if not args.keep:
        os.remove(path)
        os.rmdir(folder)


if __name__ == "__main__":
    main()
