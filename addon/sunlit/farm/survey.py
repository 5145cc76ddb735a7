"""The HDRI library survey (docs/farm.md, "HDRI library survey"): `sunlit
analyze --json --overlay` over every panorama under a folder, one task per
map, gathered into one table, as the paper surveys its HDRIs (section 3).

    python3 -m sunlit.farm analyze FOLDER --out DIR [--local [--jobs N]]
        [--partition P] [--cpus-per-task N] [--mem M] [--wait] [--ldr]
        [-- ANALYZE OPTIONS]
    python3 -m sunlit.farm analyze-task DIR INDEX      (one map: an array element)
    python3 -m sunlit.farm analyze-gather DIR          (the job after the array)

The three steps:
- plan: every panorama under FOLDER, sorted by its path relative to FOLDER
  (so a map's index is stable while the folder is unchanged), written with
  the `sunlit` program to use and the analyze options to DIR/survey-job.json;
- task INDEX: `sunlit analyze --json --overlay` on map INDEX, which writes
  DIR/maps/<name>.json (the record: the analysis, or the failure and the
  program's own message) and DIR/maps/<name>.png (the overlay);
- gather: DIR/survey.jsonl (one line per map, in index order, failures
  included) and DIR/survey.md (the table, with each map's overlay).

On Slurm (sunlit.farm.slurm) the tasks are one job array, one element per
map not yet whole, and the gather a job after it; --local runs them here.

Every file is written under a temporary name and renamed. A task whose map
already has a whole record and overlay, made from the map's present size
and modification time, is skipped, so a rerun only analyses what is missing
or failed or changed.

No bpy and no ctypes here, except the gather's one call for the IES
clear-sky ratio through sunlit.native."""

import argparse
import concurrent.futures
import json
import os
import shutil
import subprocess
import sys
import time
import urllib.parse

from . import files
from ..arguments import positive_int

ADDON = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
JOB_FILE = "survey-job.json"
JOB_FORMAT = "sunlit-survey 1"
MAPS_FOLDER = "maps"

# What `sunlit analyze` reads through OpenImageIO (docs/files.md). High
# dynamic range formats by default; PNG and JPEG only when asked (--ldr),
# because an HDRI library keeps its preview pictures in those formats beside
# the panoramas, and each would be one more `ldr_file` row.
HDR_EXTENSIONS = (".exr", ".hdr", ".pic", ".pfm", ".tif", ".tiff")
LDR_EXTENSIONS = (".png", ".jpg", ".jpeg")

# The last chunk of every PNG (ISO/IEC 15948, 11.2.5): an empty IEND chunk
# and its CRC. A file that does not end with it was cut short.
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"


class SurveyError(RuntimeError):
    """A survey that cannot be planned, run or gathered; the message names
    the file or folder and the problem."""


# ---- finding the program and the maps -------------------------------------

def find_cli():
    """The `sunlit` program: $SUNLIT_CLI, else `sunlit` on PATH, else the
    source tree's build/sunlit. Its absolute path goes into the job, so the
    tasks (on the farm's nodes too) run that same path."""
    explicit = os.environ.get("SUNLIT_CLI")
    if explicit:
        if not (os.path.isfile(explicit) and os.access(explicit, os.X_OK)):
            raise SurveyError("SUNLIT_CLI=%s is not an executable file" % explicit)
        return os.path.abspath(explicit)
    on_path = shutil.which("sunlit")
    if on_path:
        return os.path.abspath(on_path)
    built = os.path.normpath(os.path.join(ADDON, "..", "build", "sunlit"))
    if os.path.isfile(built) and os.access(built, os.X_OK):
        return built
    raise SurveyError("the sunlit program was not found (SUNLIT_CLI is not set, no sunlit on "
                      "PATH, no %s); build it with ./build.sh or set SUNLIT_CLI" % built)


def find_maps(folder, out, ldr=False):
    """The panoramas under `folder`, as paths relative to it with '/'
    between folders, sorted. Hidden files and folders and the output folder
    `out` (which may lie inside `folder`) are left out."""
    extensions = HDR_EXTENSIONS + (LDR_EXTENSIONS if ldr else ())
    out_real = os.path.realpath(out)
    found = []
    for root, folders, names in os.walk(folder):
        folders[:] = sorted(f for f in folders if not f.startswith(".")
                            and os.path.realpath(os.path.join(root, f)) != out_real)
        for name in names:
            if name.startswith(".") or not name.lower().endswith(extensions):
                continue
            relative = os.path.relpath(os.path.join(root, name), folder)
            found.append(relative.replace(os.sep, "/"))
    return sorted(found)


def output_names(paths):
    """One file name per map for its record and overlay, unique within the
    survey: the relative path without its extension, folders joined by '_'
    (sub/a.exr -> sub_a); maps that would share a name keep their extension
    (a.exr, a.hdr -> a_exr, a_hdr); any still shared gets its index."""
    def base(path, keep_extension):
        stem, extension = os.path.splitext(path)
        name = stem.replace("/", "_")
        return name + "_" + extension[1:].lower() if keep_extension else name

    plain = [base(p, False) for p in paths]
    names = [base(p, plain.count(name) > 1) for p, name in zip(paths, plain)]
    taken = {}
    for name in names:
        taken[name] = taken.get(name, 0) + 1
    return [name + "_%d" % i if taken[name] > 1 else name for i, name in enumerate(names)]


# ---- plan -----------------------------------------------------------------

def describe(folder, out, cli, analyze_options=(), ldr=False):
    """The survey's job: every map with its index, relative path and output
    name. Raises SurveyError for a folder without panoramas."""
    folder, out = os.path.abspath(folder), os.path.abspath(out)
    if not os.path.isdir(folder):
        raise SurveyError("%s is not a folder" % folder)
    paths = find_maps(folder, out, ldr)
    if not paths:
        raise SurveyError("no panoramas (%s) under %s" % (
            " ".join(HDR_EXTENSIONS + (LDR_EXTENSIONS if ldr else ())), folder))
    maps = [{"index": i, "path": path, "name": name}
            for i, (path, name) in enumerate(zip(paths, output_names(paths)))]
    return {"format": JOB_FORMAT, "folder": folder, "out": out, "cli": cli,
            "analyze_options": list(analyze_options), "ldr": bool(ldr), "maps": maps}


def read_job(out):
    path = os.path.join(out, JOB_FILE)
    try:
        with open(path) as f:
            job = json.load(f)
    except FileNotFoundError:
        raise SurveyError("%s: no survey here (plan it first)" % path) from None
    except (OSError, ValueError) as error:
        raise SurveyError("%s: unreadable: %s" % (path, error)) from None
    if not isinstance(job, dict) or job.get("format") != JOB_FORMAT:
        raise SurveyError("%s: not a survey job (format %r, expected %r)"
                          % (path, job.get("format") if isinstance(job, dict) else None,
                             JOB_FORMAT))
    # The survey is known by its folder: a copied or moved one is still
    # whole there.
    job["out"] = os.path.abspath(out)
    return job


def plan(folder, out, analyze_options=(), ldr=False, cli=None):
    """Plan the survey into `out` (created) and return the job. A folder
    that already holds a survey made with other analyze options is refused:
    its whole records would be skipped and mixed with the new ones."""
    os.makedirs(os.path.join(out, MAPS_FOLDER), exist_ok=True)
    job = describe(folder, out, cli or find_cli(), analyze_options, ldr)
    if os.path.exists(os.path.join(out, JOB_FILE)):
        old = read_job(out)
        if old.get("analyze_options") != job["analyze_options"]:
            raise SurveyError("%s holds a survey made with the analyze options %r, not %r: "
                              "use another --out or remove it"
                              % (job["out"], old.get("analyze_options"),
                                 job["analyze_options"]))
    files.write_json(os.path.join(out, JOB_FILE), job)
    return job


# ---- task -----------------------------------------------------------------

def record_path(job, entry):
    return os.path.join(job["out"], MAPS_FOLDER, entry["name"] + ".json")


def overlay_path(job, entry):
    return os.path.join(job["out"], MAPS_FOLDER, entry["name"] + ".png")


def png_is_whole(path):
    try:
        with open(path, "rb") as f:
            head = f.read(len(PNG_SIGNATURE))
            f.seek(0, os.SEEK_END)
            if f.tell() < len(PNG_SIGNATURE) + len(PNG_END):
                return False
            f.seek(-len(PNG_END), os.SEEK_END)
            return head == PNG_SIGNATURE and f.read() == PNG_END
    except OSError:
        return False


def read_record(path):
    """The record at `path`, or None when it is missing or not whole."""
    try:
        with open(path) as f:
            record = json.load(f)
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) and "status" in record else None


def source_stamp(path):
    info = os.stat(path)
    return info.st_size, info.st_mtime_ns


def is_whole(job, entry):
    """A map is done when its record says ok, was made from the map as it
    is now (size and modification time) and its overlay is a whole PNG."""
    record = read_record(record_path(job, entry))
    if not record or record.get("status") != "ok":
        return False
    try:
        size, mtime_ns = source_stamp(os.path.join(job["folder"], entry["path"]))
    except OSError:
        return False
    return (record.get("source_size") == size and record.get("source_mtime_ns") == mtime_ns
            and png_is_whole(overlay_path(job, entry)))


def failure_message(process, cli):
    """What went wrong, in the program's own words: its stderr (which names
    the file), else the error of its JSON line, else how it ended."""
    text = process.stderr.strip()
    if text:
        return text
    for line in reversed(process.stdout.splitlines()):
        try:
            line = json.loads(line)
        except ValueError:
            continue
        if isinstance(line, dict) and line.get("error"):
            return line["error"]
    if process.returncode < 0:
        return "%s was killed by signal %d" % (cli, -process.returncode)
    return "%s exited with status %d and no message" % (cli, process.returncode)


def analysis_line(stdout):
    """The analysis object of a successful run: its one JSON line."""
    lines = [line for line in stdout.splitlines() if line.strip()]
    if len(lines) != 1:
        return None
    try:
        value = json.loads(lines[0])
    except ValueError:
        return None
    return value if isinstance(value, dict) and "error" not in value else None


def run_task(job, index, out=sys.stdout):
    """Analyse map `index` of `job` unless it is whole; returns
    ("skipped" | "ok" | "failed", the record or None)."""
    maps = job["maps"]
    if not 0 <= index < len(maps):
        raise SurveyError("map index %d: the survey in %s has maps 0 to %d"
                          % (index, job["out"], len(maps) - 1))
    entry = maps[index]
    if is_whole(job, entry):
        print("sunlit.farm: map %d %s is whole, skipped" % (index, entry["path"]), file=out,
              flush=True)
        return "skipped", None
    source = os.path.join(job["folder"], entry["path"])
    final_record, final_overlay = record_path(job, entry), overlay_path(job, entry)
    # The staging picture keeps .png last: the library picks the format by
    # the extension.
    staging_overlay = "%s.part%d.png" % (final_overlay[:-len(".png")], os.getpid())
    record = {"index": index, "map": entry["path"], "name": entry["name"]}
    start = time.monotonic()
    try:
        size, mtime_ns = source_stamp(source)
        record.update(source_size=size, source_mtime_ns=mtime_ns)
    except OSError as error:
        process = None
        message = "%s: %s" % (source, error.strerror or error)
    else:
        command = [job["cli"], "analyze", "--json", *job["analyze_options"],
                   "--overlay", staging_overlay, source]
        try:
            process = subprocess.run(command, capture_output=True, text=True,
                                     stdin=subprocess.DEVNULL)
        except OSError as error:
            raise SurveyError("cannot run %s: %s" % (job["cli"], error)) from None
        message = None
    analysis = analysis_line(process.stdout) if process and process.returncode == 0 else None
    record["seconds"] = round(time.monotonic() - start, 3)
    if analysis is not None and png_is_whole(staging_overlay):
        os.replace(staging_overlay, final_overlay)
        record.update(status="ok", analysis=analysis,
                      overlay=MAPS_FOLDER + "/" + os.path.basename(final_overlay))
        if process.stderr.strip():
            # A note the program gave beside a good analysis (such as
            # --calibrate-from-sun finding nothing to apply).
            record["notes"] = process.stderr.strip()
    else:
        if message is None:
            message = (failure_message(process, job["cli"]) if process.returncode != 0
                       else "%s gave no analysis or no overlay for %s" % (job["cli"], source))
        for stale in (staging_overlay, final_overlay):
            if os.path.exists(stale):
                os.remove(stale)
        record.update(status="failed", error=message)
    files.write_json(final_record, record)
    if record["status"] == "ok":
        print("sunlit.farm: map %d %s: %s (%.2f s)" % (index, entry["path"],
              analysis.get("verdict"), record["seconds"]), file=out, flush=True)
    else:
        print("sunlit.farm: map %d %s FAILED: %s" % (index, entry["path"], message),
              file=out, flush=True)
    return record["status"], record


# ---- gather ---------------------------------------------------------------

def the_sun(analysis):
    """The source the analysis takes for the sun (is_sun), or None."""
    for source in analysis.get("sources") or ():
        if source.get("is_sun"):
            return source
    return None


def ies_clear_ratio(elevation_deg):
    """E_sun,h / E_sky,h of the IES clear sky at the sun's elevation
    (Gillette 1984, sunlit_daylight_compute; docs/sky.md): the figure a
    photographed sun:sky ratio is measured against, the target of the
    analysis's sun_underestimated warning. None below the horizon."""
    if elevation_deg is None or not elevation_deg > 0.0:
        return None
    try:
        from .. import native
        return native.daylight(elevation_deg)["ratio"]
    except (ImportError, RuntimeError) as error:  # no numpy, or native.SunlitError
        raise SurveyError("the gather needs the Sunlit library for the IES clear-sky ratio: "
                          "%s" % error) from None


def gather_lines(job):
    """One dict per map, in index order: its record, or a `missing` line
    for a map whose task left nothing whole."""
    lines = []
    for entry in job["maps"]:
        record = read_record(record_path(job, entry))
        if record is None:
            record = {"index": entry["index"], "map": entry["path"], "name": entry["name"],
                      "status": "missing",
                      "error": "no result: the task of map %d did not run or did not finish"
                               % entry["index"]}
        elif record.get("status") == "ok":
            sun = the_sun(record["analysis"])
            record["ies_clear_sun_sky_ratio"] = (
                ies_clear_ratio(sun.get("elevation_deg")) if sun else None)
        lines.append(record)
    return lines


def figure(value, digits=3):
    """A number as the CLI's table prints it (%g); None (JSON's NaN/Inf)
    as a dash."""
    return "—" if value is None else "%.*g" % (digits, value)


def cell(text):
    """Text for a Markdown table cell: a '|' would end the cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


MD_COLUMNS = ("#", "map", "size", "sources", "sun", "elevation / azimuth °",
              "DR floored", "E_h sources", "E_h sky", "sun:sky", "IES clear sun:sky",
              "scale (nits/unit)", "verdict", "warnings", "overlay")


def markdown_row(line):
    name = cell(line["map"])
    if line["status"] != "ok":
        blank = ["—"] * (len(MD_COLUMNS) - 5)
        return [str(line["index"]), name] + blank + [
            "**%s**: %s" % (line["status"], cell(line["error"])), "—", "—"]
    a = line["analysis"]
    sun = the_sun(a)
    if sun:
        found = "clipped" if sun.get("clipped") else "yes"
        # Two decimals, as the CLI's own table prints them.
        direction = "%s / %s" % tuple("—" if sun.get(k) is None else "%.2f" % sun[k]
                                      for k in ("elevation_deg", "azimuth_deg"))
    else:
        found, direction = "no", "—"
    scale = "%s (%s)" % (figure(a.get("nits_per_unit")), a.get("nits_per_unit_source"))
    overlay = urllib.parse.quote(line["overlay"])
    return [str(line["index"]), name, "%d × %d" % (a["width"], a["height"]),
            str(len(a.get("sources") or ())), found, direction,
            figure(a.get("dynamic_range_floored")), figure(a.get("sources_illuminance_h")),
            figure(a.get("sky_illuminance_h")), figure(a.get("sun_sky_ratio")),
            figure(line.get("ies_clear_sun_sky_ratio")), scale, a.get("verdict", "—"),
            cell(", ".join(a.get("warnings") or ()) or "—"),
            '[<img src="%s" width="256" alt="%s overlay">](%s)' % (overlay, name, overlay)]


def markdown(job, lines):
    ok = [line for line in lines if line["status"] == "ok"]
    suns = [line for line in ok if the_sun(line["analysis"])]
    failed = [line for line in lines if line["status"] != "ok"]
    text = ["# HDRI survey of %s" % job["folder"], "",
            "%d map(s): %d analysed, %d with a sun, %d failed. `sunlit analyze --json%s` on "
            "each; the overlays show the 45° segments, the regions and a cross at each source."
            % (len(lines), len(ok), len(suns), len(failed),
               "".join(" " + o for o in job["analyze_options"])), "",
            "Columns (docs/detection.md): the sun is the source taken for it (`is_sun`), "
            "*clipped* when its plateau says the file lost most of its energy; elevation and "
            "azimuth are from the horizon and from north towards east; DR floored is the "
            "dynamic range with values under 1 cd/m² raised to 1 (the paper: ≥ 1e6 with a "
            "visible sun, ≥ 1e5 partly cloudy); E_h is the horizontal illuminance of the "
            "sources (the sun and any other) and of the rest of the sky, in lux when the scale is known and in map units when "
            "it is only assumed (`default`); sun:sky is their ratio, against the IES clear "
            "sky's ratio at the sun's elevation (the paper's 4:1 holds near 35–40°).", "",
            "| " + " | ".join(MD_COLUMNS) + " |",
            "|" + "---|" * len(MD_COLUMNS)]
    text += ["| " + " | ".join(markdown_row(line)) + " |" for line in lines]
    return "\n".join(text) + "\n"


def gather(job, out=sys.stdout):
    """Write DIR/survey.jsonl and DIR/survey.md; returns the lines."""
    lines = gather_lines(job)
    files.write_text(os.path.join(job["out"], "survey.jsonl"),
                      "".join(json.dumps(line, sort_keys=True) + "\n" for line in lines))
    files.write_text(os.path.join(job["out"], "survey.md"), markdown(job, lines))
    failed = [line for line in lines if line["status"] != "ok"]
    print("sunlit.farm: survey of %d map(s) gathered, %d failed: %s"
          % (len(lines), len(failed), os.path.join(job["out"], "survey.md")), file=out,
          flush=True)
    return lines


# ---- the local runner -----------------------------------------------------

def run_local(job, jobs=1, out=sys.stdout):
    """Every task here, `jobs` at a time, then the gather. Returns
    (lines, counts) with counts of ok, failed, skipped and the wall time."""
    start = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(lambda i: run_task(job, i, out)[0], range(len(job["maps"]))))
    lines = gather(job, out)
    counts = {state: results.count(state) for state in ("ok", "failed", "skipped")}
    counts["seconds"] = time.monotonic() - start
    return lines, counts


# ---- on Slurm -------------------------------------------------------------

# The same file and fields as a render job's (sunlit.farm.submit), so that
# `sunlit farm cancel DIR` cancels a survey too.
SLURM_FILE = "slurm.json"


def slurm_ids(record):
    return [j for j in ((record or {}).get("array"), (record or {}).get("after")) if j]


def read_slurm_record(folder):
    try:
        with open(os.path.join(folder, SLURM_FILE)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def submit(job, python, partition=None, cpus_per_task=None, mem=None, out=sys.stdout):
    """Queue one array element per map not yet whole and, after the whole
    array (afterany: also when maps failed), the gather; the job ids go to
    DIR/slurm.json. Returns that record."""
    from . import slurm
    folder = job["out"]
    previous = read_slurm_record(folder)
    if previous and slurm.active(slurm_ids(previous)):
        raise SurveyError("%s has a survey in the queue (Slurm jobs %s): wait for it, or "
                          "`sunlit farm cancel %s`" % (folder, ", ".join(
                              slurm_ids(previous)), folder))
    todo = [entry["index"] for entry in job["maps"] if not is_whole(job, entry)]
    task = [python, "-m", "sunlit.farm", "analyze-task", folder, slurm.ARRAY_INDEX]
    after = [python, "-m", "sunlit.farm", "analyze-gather", folder]
    env = {"PYTHONPATH": ADDON}
    if os.environ.get("SUNLIT_LIBRARY"):
        env["SUNLIT_LIBRARY"] = os.environ["SUNLIT_LIBRARY"]
    for stale in ("survey.jsonl", "survey.md"):
        if os.path.exists(os.path.join(folder, stale)):
            os.unlink(os.path.join(folder, stale))  # the previous run's
    record = slurm.submit_array("sunlit-survey", task, todo, os.path.join(folder, "logs"),
                                after=after, options=slurm.resources(partition,
                                                                     cpus_per_task, mem),
                                env=env, chdir=folder)
    record.update(task_command=task, after_command=after)
    files.write_json(os.path.join(folder, SLURM_FILE), record)
    print("sunlit.farm: submitted the survey of %s: %d of %d map(s) (%s) as Slurm job array "
          "%s, then job %s (gather)%s" % (
              job["folder"], len(todo), len(job["maps"]), record["array_spec"] or "none left",
              record["array"] or "-", record["after"],
              "; %d already whole" % (len(job["maps"]) - len(todo))
              if len(todo) != len(job["maps"]) else ""), file=out, flush=True)
    return record


def wait(job, record, out=sys.stdout, poll_s=2.0):
    """Block until the array and the gather have ended; the survey's lines
    (gathered here when the gather job did not write them: cancelled)."""
    from . import slurm
    slurm.wait(slurm_ids(record), poll_s=poll_s)
    if not os.path.exists(os.path.join(job["out"], "survey.jsonl")):
        return gather(job, out)
    with open(os.path.join(job["out"], "survey.jsonl")) as f:
        return [json.loads(line) for line in f]


# ---- command line ---------------------------------------------------------

def parser():
    p = argparse.ArgumentParser(
        prog="sunlit farm analyze",
        description="Survey an HDRI library: sunlit analyze on every panorama under FOLDER, "
                    "one task per map, gathered into DIR/survey.jsonl and DIR/survey.md. "
                    "Options after '--' go to sunlit analyze (--calibrate-from-sun, "
                    "--nits-per-unit K, the detection options).")
    p.add_argument("folder", metavar="FOLDER")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="the survey's folder (on storage every node sees, for Slurm)")
    p.add_argument("--local", action="store_true",
                   help="run the tasks on this machine instead of Slurm, then gather")
    p.add_argument("--jobs", type=positive_int, metavar="N",
                   help="with --local: N tasks at a time (default 1)")
    p.add_argument("--partition", metavar="P", help="Slurm: default the cluster's")
    p.add_argument("--cpus-per-task", type=positive_int, metavar="N",
                   help="Slurm: CPUs of each task (default the cluster's)")
    p.add_argument("--mem", metavar="M", help="Slurm: memory of each task (default none asked)")
    p.add_argument("--python", default=sys.executable, metavar="PROGRAM",
                   help="Slurm: the nodes' Python 3 (default this one)")
    p.add_argument("--wait", action="store_true",
                   help="Slurm: wait for the survey; exit 1 when a map failed")
    p.add_argument("--ldr", action="store_true",
                   help="also survey PNG and JPEG files (display-referred)")
    return p


def split_analyze_options(argv):
    """The arguments before '--', and the analyze options after it."""
    argv = list(argv)
    if "--" in argv:
        at = argv.index("--")
        return argv[:at], argv[at + 1:]
    return argv, []


def report(lines, out=sys.stdout, err=sys.stderr, counts=None):
    """The closing lines; the exit status (1 when a map failed). `counts`:
    what this run did (the local runner's), when known."""
    failed = [line for line in lines if line["status"] != "ok"]
    done = ""
    if counts is not None:
        done = " (this run: %d analysed, %d skipped as whole; %.2f s)" % (
            counts["ok"] + counts["failed"], counts["skipped"], counts["seconds"])
    print("sunlit.farm: survey of %d map(s): %d ok, %d failed%s"
          % (len(lines), len(lines) - len(failed), len(failed), done), file=out, flush=True)
    if failed:
        print("sunlit farm analyze: failed: %s" % "; ".join(
            "%s (%s)" % (line["map"], line["error"].splitlines()[0]) for line in failed),
            file=err)
        return 1
    return 0


def analyze_main(argv=None):
    """`sunlit farm analyze`: plan, then run here (--local) or on Slurm.
    Exit status 0, 1 (a map failed, or the survey could not run), 2 (usage,
    or no survey to make)."""
    ours, analyze_options = split_analyze_options(sys.argv[1:] if argv is None else argv)
    args = parser().parse_args(ours)
    slurm_only = [name for name, value in (("--partition", args.partition),
                                           ("--cpus-per-task", args.cpus_per_task),
                                           ("--mem", args.mem), ("--wait", args.wait))
                  if value]
    if args.local and slurm_only:
        print("sunlit farm analyze: %s: for Slurm, not with --local" % ", ".join(slurm_only),
              file=sys.stderr)
        return 2
    if args.jobs and not args.local:
        print("sunlit farm analyze: --jobs: with --local only", file=sys.stderr)
        return 2
    try:
        job = plan(args.folder, args.out, analyze_options, args.ldr)
    except SurveyError as error:
        print("sunlit farm analyze: %s" % error, file=sys.stderr)
        return 2
    try:
        if args.local:
            lines, counts = run_local(job, args.jobs or 1)
            return report(lines, counts=counts)
        if shutil.which("sbatch") is None:
            raise SurveyError("sbatch is not on PATH (Slurm's client commands; Debian: "
                              "slurm-client); --local runs the survey here")
        record = submit(job, args.python, args.partition, args.cpus_per_task, args.mem)
        if args.wait:
            return report(wait(job, record))
        return 0
    except (RuntimeError, OSError) as error:  # SurveyError, slurm.SlurmError
        print("sunlit farm analyze: %s" % error, file=sys.stderr)
        return 1


def task_main(argv=None):
    """`sunlit farm analyze-task DIR INDEX`: one map (an array element).
    Exit status 0 (analysed or whole), 1 (the map failed, recorded)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if len(argv) != 2:
        print("usage: sunlit farm analyze-task DIR INDEX", file=sys.stderr)
        return 2
    try:
        index = int(argv[1])
    except ValueError:
        print("sunlit farm analyze-task: INDEX %r is not a whole number" % argv[1],
              file=sys.stderr)
        return 2
    try:
        status, _ = run_task(read_job(os.path.abspath(argv[0])), index)
    except (SurveyError, OSError) as error:
        print("sunlit farm analyze-task: %s" % error, file=sys.stderr)
        return 1
    return 1 if status == "failed" else 0


def gather_main(argv=None):
    """`sunlit farm analyze-gather DIR`: survey.jsonl and survey.md (the job
    after the array). Exit status 1 when a map failed or has no result."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if len(argv) != 1:
        print("usage: sunlit farm analyze-gather DIR", file=sys.stderr)
        return 2
    try:
        lines = gather(read_job(os.path.abspath(argv[0])))
    except (SurveyError, OSError) as error:
        print("sunlit farm analyze-gather: %s" % error, file=sys.stderr)
        return 1
    return report(lines)
