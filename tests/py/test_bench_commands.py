"""The manuals cannot name a command that does not exist, and every benchmark
can be run from bench/run.sh (no benchmark is run here).

- `bench/run.sh --list` prints its groups (name, kind, the manual sections
  that quote it, what it runs); every section it names is a heading of that
  manual, and every program under bench/ is reachable from a group: named in
  what the group runs, or used by (named in the source of) a program that is.
- Every command docs/*.md and README.md name exists: `bench/run.sh GROUP`
  is a group, a path under bench/, tests/, native/ or addon/ is a file or
  folder, a `bench_NAME` program is a bench/ source, `sunlit SUBCOMMAND` is
  one of the CLI's subcommands (native/cli/cli_main.c's table), `./build.sh
  TARGET` is one of build.sh's targets, and the options a manual gives a
  bench program or script are options that program parses.
"""

import os
import re
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BENCH = os.path.join(ROOT, "bench")
META_GROUPS = {"all", "native", "blender", "--list"}


def read(path):
    with open(os.path.join(ROOT, path), encoding="utf-8") as f:
        return f.read()


def manuals():
    names = sorted(n for n in os.listdir(os.path.join(ROOT, "docs")) if n.endswith(".md"))
    return ["README.md"] + [os.path.join("docs", n) for n in names]


def manual_text():
    return {path: read(path) for path in manuals()}


@pytest.fixture(scope="module")
def groups():
    out = subprocess.run(["bash", os.path.join(BENCH, "run.sh"), "--list"],
                         capture_output=True, text=True, timeout=60, check=True).stdout
    rows = {}
    for line in out.splitlines():
        fields = line.split("\t")
        assert len(fields) == 4, f"--list row is not name, kind, sections, runs: {line!r}"
        name, kind, sections, runs = fields
        assert name not in rows, f"group {name} listed twice"
        assert kind in ("native", "blender"), line
        rows[name] = (kind, sections, runs)
    assert rows, "bench/run.sh --list printed no group"
    return rows


def bench_programs():
    """Every program under bench/: the C benchmarks (by their executable's
    name) and the scripts, as paths from the root."""
    found = []
    for folder in ("bench", os.path.join("bench", "blender")):
        for name in sorted(os.listdir(os.path.join(ROOT, folder))):
            path = os.path.join(folder, name)
            if name.endswith(".c"):
                found.append(name[:-2])
            elif name.endswith((".py", ".sh")) and path != os.path.join("bench", "run.sh"):
                found.append(path)
    return found


def source_of(program):
    if program.startswith("bench_"):
        return read(os.path.join("bench", program + ".c"))
    return read(program)


def test_list_names_real_sections(groups):
    for name, (_, sections, _) in groups.items():
        manual, _, headings = sections.partition(": ")
        assert os.path.isfile(os.path.join(ROOT, manual)), f"{name}: no manual {manual}"
        titles = [line.lstrip("#").strip() for line in read(manual).splitlines()
                  if line.startswith("#")]
        for heading in headings.split("; "):
            assert any(t.startswith(heading) for t in titles), \
                f"group {name}: {manual} has no section {heading!r}"


def test_every_bench_program_is_reachable_from_run_sh(groups):
    programs = bench_programs()
    named = " ".join(runs for _, _, runs in groups.values())
    reached = [p for p in programs if re.search(r"(^|[\s(])" + re.escape(p) + r"($|[\s)])", named)]
    for p in reached:
        assert p.startswith("bench_") or os.path.isfile(os.path.join(ROOT, p))
    # A helper (car_scene.py, compare.py, throughput_scene.py, ...) is reached
    # through a program that uses it: its name or module name in that source.
    changed = True
    while changed:
        changed = False
        text = "\n".join(source_of(p) for p in reached)
        for p in programs:
            if p in reached:
                continue
            stem = os.path.splitext(os.path.basename(p))[0]
            if re.search(r"\b" + re.escape(stem) + r"\b", text):
                reached.append(p)
                changed = True
    missing = sorted(set(programs) - set(reached))
    assert not missing, f"bench programs no group of bench/run.sh runs: {missing}"


def test_run_sh_groups_have_functions(groups):
    script = read(os.path.join("bench", "run.sh"))
    for name in groups:
        assert re.search(r"^group_" + name.replace("-", "_") + r"\(\)", script, re.M), \
            f"bench/run.sh lists {name} but has no group_{name.replace('-', '_')}"


def test_run_sh_rejects_unknown_group():
    result = subprocess.run(["bash", os.path.join(BENCH, "run.sh"), "no-such-group"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "usage" in result.stderr


def test_manuals_name_only_existing_run_sh_groups(groups):
    bad = []
    for path, text in manual_text().items():
        for group in re.findall(r"bench/run\.sh\s+([A-Za-z0-9_-]+)", text):
            if group not in groups and group not in META_GROUPS:
                bad.append(f"{path}: bench/run.sh {group}")
    assert not bad, bad


# Paths the manuals name that are made by a run, not kept in the tree.
GENERATED = re.compile(r"(^|/)(build|out|lib)(/|$)|\*|<|NAME|GROUP")


def test_manuals_name_only_existing_paths():
    bad = []
    for path, text in manual_text().items():
        for ref in re.findall(r"(?<![\w./-])((?:bench|tests|native|addon)/[\w./*-]*[\w/*])", text):
            ref = ref.rstrip(".")
            if GENERATED.search(ref):
                continue
            if not os.path.exists(os.path.join(ROOT, ref)):
                bad.append(f"{path}: {ref}")
    assert not bad, f"the manuals name paths that do not exist: {sorted(set(bad))}"


def test_manuals_name_only_existing_bench_programs():
    programs = set(bench_programs())
    names = {os.path.splitext(os.path.basename(p))[0] for p in programs} | programs
    bad = []
    for path, text in manual_text().items():
        for name in re.findall(r"\b(bench_[a-z_]+[a-z])\b", text):
            if name not in names and not name.startswith("bench_scenes") \
                    and not name.startswith("bench_sun_map") and not name.startswith("bench_util"):
                bad.append(f"{path}: {name}")
    assert not bad, sorted(set(bad))


def cli_subcommands():
    table = read(os.path.join("native", "cli", "cli_main.c"))
    found = set(re.findall(r'^\s*\{"([a-z-]+)",\s*sunlit_cmd_', table, re.M))
    assert {"analyze", "probe"} <= found, "native/cli/cli_main.c's command table not found"
    return found


def test_manuals_name_only_existing_cli_subcommands():
    commands = cli_subcommands()
    bad = []
    for path, text in manual_text().items():
        for name in re.findall(r"`(?:build/)?sunlit ([a-z][a-z-]*)", text):
            if name not in commands:
                bad.append(f"{path}: sunlit {name}")
    assert not bad, sorted(set(bad))


def test_manuals_name_only_existing_build_sh_targets():
    script = read("build.sh")
    case = script[script.rindex('case "${1:-build}" in'):]
    targets = set(re.findall(r"^\s*([a-z|]+)\)", case, re.M))
    targets = {t for alternatives in targets for t in alternatives.split("|")}
    assert {"build", "test", "bench", "demo"} <= targets, targets
    bad = []
    for path, text in manual_text().items():
        for name in re.findall(r"`\./build\.sh ([a-z]+)", text):
            if name not in targets:
                bad.append(f"{path}: ./build.sh {name}")
    assert not bad, sorted(set(bad))


def test_manuals_give_bench_programs_only_options_they_parse():
    """`bench_sampler --sampler sobol`, `bench_speed.py --quick`: each option
    a manual writes right after a bench program's name (inside one code span)
    appears in that program's source as a string."""
    programs = bench_programs()
    by_name = {}
    for p in programs:
        by_name[os.path.basename(p)] = p
        by_name[os.path.splitext(os.path.basename(p))[0]] = p
    bad = []
    for path, text in manual_text().items():
        for span in re.findall(r"`([^`]+)`", text):
            match = re.search(r"\b(bench_[a-z_]+(?:\.py)?)\b(.*)", span)
            if not match or match.group(1) not in by_name:
                continue
            source = source_of(by_name[match.group(1)])
            for option in re.findall(r"(?<![\w-])(--[a-z][a-z-]*)", match.group(2)):
                if f'"{option}"' not in source:
                    bad.append(f"{path}: {match.group(1)} {option}")
    assert not bad, sorted(set(bad))
