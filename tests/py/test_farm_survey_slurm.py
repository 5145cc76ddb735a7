"""The HDRI library survey on Slurm: a throw-away one-node cluster
(tests/blender/slurm_cluster.py) runs `python3 -m sunlit.farm analyze
--wait` on three maps (a clear sky, an overcast sky, a truncated file) as
one array element per map and a gather job after them. The survey equals
the local runner's; the broken map's failure is gathered; a resubmission
queues only the maps that are not whole. Needs root and Debian's slurm-wlm and munge."""

import json
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ADDON = os.path.join(HERE, "..", "..", "addon")
sys.path.insert(0, ADDON)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "blender"))
from sunlit import native  # noqa: E402
import slurm_cluster  # noqa: E402
import survey_maps  # noqa: E402

CLI = os.path.abspath(os.environ.get("SUNLIT_CLI") or os.path.join(HERE, "..", "..", "build",
                                                                   "sunlit"))
MAPS = ["broken.exr", "clear.exr", "sky/overcast.exr"]

pytestmark = pytest.mark.skipif(bool(slurm_cluster.why_unavailable()),
                                reason=slurm_cluster.why_unavailable() or "available")


def farm(env, *args):
    return subprocess.run([sys.executable, "-m", "sunlit.farm", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=600)


def lines_of(out):
    with open(out / "survey.jsonl") as f:
        lines = [json.loads(line) for line in f]
    for line in lines:
        line.pop("seconds")
    return lines


def test_survey_on_a_one_node_cluster(tmp_path):
    library = tmp_path / "library"
    survey_maps.write_library(native, library, MAPS)
    out = tmp_path / "survey"
    with slurm_cluster.Cluster() as cluster:
        env = dict(cluster.env, SUNLIT_CLI=CLI, PYTHONPATH=ADDON)
        first = farm(env, "analyze", library, "--out", out, "--wait")
        assert first.returncode == 1, first.stdout + first.stderr + cluster.logs()
        assert "3 of 3 map(s) (0-2)" in first.stdout
        assert "broken.exr (sunlit analyze: %s" % (library / "broken.exr") in first.stderr
        record = json.loads((out / "slurm.json").read_text())
        assert record["array"] and record["after"] and record["array_spec"] == "0-2"
        for index in range(3):
            assert (out / "logs" / ("slurm-%s_%d.out" % (record["array"], index))).exists()
        lines = lines_of(out)
        assert [line["map"] for line in lines] == MAPS
        assert [line["status"] for line in lines] == ["failed", "ok", "ok"]
        assert lines[1]["analysis"]["verdict"] == "visible_sun"
        assert "no_source" in lines[2]["analysis"]["warnings"]
        assert "sky/overcast.exr" in (out / "survey.md").read_text()
        # The same survey as the local runner's, line for line.
        local = tmp_path / "local"
        assert farm(env, "analyze", library, "--out", local, "--local").returncode == 1
        assert lines_of(local) == lines
        # A resubmission queues only what is not whole: the failed map and
        # the one whose overlay went missing.
        kept = os.stat(out / "maps" / "sky_overcast.json").st_mtime_ns
        (out / "maps" / "clear.png").unlink()
        again = farm(env, "analyze", library, "--out", out, "--wait")
        assert again.returncode == 1
        assert "2 of 3 map(s) (0-1)" in again.stdout and "1 already whole" in again.stdout
        assert os.stat(out / "maps" / "sky_overcast.json").st_mtime_ns == kept
        assert lines_of(out) == lines
