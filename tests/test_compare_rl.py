"""``benchmarks/compare_rl.py --quick``: the side-by-side runs end to end and reports in motions."""

import json
import subprocess
import sys

import pytest

from conftest import ROOT


def _quick(tmp_path, *learners) -> dict:
    out = subprocess.run([sys.executable, ROOT / "benchmarks" / "compare_rl.py", "--quick",
                          "--only", *learners, "--out", tmp_path], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    assert "| learner | motions to 90 % success |" in out.stdout
    return json.loads((tmp_path / "compare_rl.json").read_text())


def test_the_quick_compare_counts_nico_life_in_motions_from_nothing_and_from_its_curriculum(tmp_path):
    got = _quick(tmp_path, "nico-life", "nothing")
    assert set(got["curves"]) == {"nico-life", "nico-life from nothing"}
    for name, runs in got["curves"].items():
        curve = runs[0]
        assert all(p["motions"] <= p["moves"] for p in curve), "a motion's stops are moves"
        assert [p["motions"] for p in curve] == sorted(p["motions"] for p in curve)
    nothing = got["curves"]["nico-life from nothing"][0]
    assert nothing[0]["motions"] == 0 and nothing[0]["success"] == 0.0, "from nothing: no reach"
    assert (tmp_path / "compare_rl.png").stat().st_size > 10_000


def test_the_quick_compare_trains_sac_with_her_on_the_goal_observation(tmp_path):
    pytest.importorskip("stable_baselines3")
    got = _quick(tmp_path, "sac-her")
    curve = got["curves"]["SAC+HER"][0]
    assert curve[0]["motions"] == 0 and curve[-1]["motions"] >= 1_100
    assert all(p["motions"] == p["moves"] for p in curve), "an environment step is one motion"
