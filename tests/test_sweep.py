"""Sweeps end to end: local workers and Ray, each run's digest equal to ``nico-life run`` of its
scenario, reruns that skip or resume, a killed or interrupted driver, bad sweep files, the
summary's figures and intervals checked by hand."""

import json
import os
import shutil
import signal
import sqlite3
import subprocess
import time

import numpy as np
import pytest

from conftest import TINY, cli, cmd, one_error_line, stats_json
from nico_life.store import MemoryStore, StoreError
from nico_life.sweep.spec import SweepError, parse_sweep
from nico_life.sweep.stats import mean_ci, t_975

# the tiny scenario, smaller still: 6 steps, the lock at step 3
SCENARIO = (TINY.replace("steps: 16", "steps: 6").replace("checkpoint_every: 4", "checkpoint_every: 3")
            .replace("40", "20").replace("epochs: 3", "epochs: 2").replace("at: 8", "at: 3")
            .replace("experience_capacity: 2000", "experience_capacity: 1000"))
SWEEP = """\
name: tiny-sweep
scenario: tiny.yaml
seeds: [1, 2]
grid:
  schedule.reach_attempts: [2, 4]
"""
RUNS = ["reach_attempts=2-seed1", "reach_attempts=2-seed2", "reach_attempts=4-seed1",
        "reach_attempts=4-seed2"]


def last_step(path) -> int:
    try:
        with MemoryStore.open(path, writer=False) as st:
            return st.last_step() or 0
    except StoreError:
        return 0


def digests(folder) -> dict:
    return {r: stats_json(folder / f"{r}.sqlite")["digest"] for r in RUNS}


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    (d / "tiny.yaml").write_text(SCENARIO)
    (d / "sweep.yaml").write_text(SWEEP)
    run = cli("sweep", d / "sweep.yaml", "--out", d / "out", "--jobs", 2, "--quiet")
    assert run.returncode == 0, run.stderr
    return d, run, digests(d / "out")


@pytest.mark.slow
def test_a_sweep_runs_every_point_and_seed_as_nico_life_run_would(swept, tmp_path):
    d, run, found = swept
    assert "4 run(s) done" in run.stdout and "tiny-sweep" in run.stdout
    for run_id in RUNS[1:3]:  # one run of each grid point, checked against a plain run
        with MemoryStore.open(d / "out" / f"{run_id}.sqlite", writer=False) as st:
            text = st.run_info()["scenario"]
        assert f"reach_attempts: {run_id.split('=')[1][0]}" in text
        (tmp_path / "one.yaml").write_text(text)
        assert cli("run", tmp_path / "one.yaml", "--db", tmp_path / f"{run_id}.db",
                   "--quiet").returncode == 0
        assert stats_json(tmp_path / f"{run_id}.db")["digest"] == found[run_id]
    again = cli("sweep", d / "sweep.yaml", "--out", d / "out", "--quiet")
    assert again.returncode == 0 and "0 run(s) done, 4 already finished" in again.stdout
    assert digests(d / "out") == found
    (tmp_path / "tiny.yaml").write_text(SCENARIO.replace("epochs: 2", "epochs: 3"))
    (tmp_path / "sweep.yaml").write_text(SWEEP)
    changed = cli("sweep", tmp_path / "sweep.yaml", "--out", d / "out", "--quiet")
    assert changed.returncode == 2 and "another scenario" in one_error_line(changed.stderr)
    assert digests(d / "out") == found, "a changed sweep never touches the old runs"


@pytest.mark.slow
def test_the_summary_matches_a_hand_computation(swept):
    d, _, _ = swept
    summary = json.loads((d / "out" / "summary.json").read_text())
    assert [p["label"] for p in summary["points"]] == ["schedule.reach_attempts=2",
                                                       "schedule.reach_attempts=4"]
    point = summary["points"][1]
    assert point["seeds"] == [1, 2] and point["runs"] == RUNS[2:]
    finals, close = [], []
    for run_id in point["runs"]:  # the last window: steps 1..6 (6 steps, window max(5, 6 // 10))
        conn = sqlite3.connect(d / "out" / f"{run_id}.sqlite")
        errors = [v for (v,) in conn.execute("SELECT value FROM metrics WHERE "
                                             "name = 'reach_error_cm' AND step >= 1")]
        conn.close()
        finals.append(np.mean(np.array(errors) <= 3.0))
        close.append(np.mean(np.array(errors) <= 1.0))
    got = point["final_success_rate"]
    assert point["final_success_1cm_rate"]["values"] == pytest.approx(close), "beside 3 cm"
    assert got["values"] == pytest.approx(finals) and got["mean"] == pytest.approx(np.mean(finals))
    half = 12.706 * np.std(finals, ddof=1) / np.sqrt(2)
    assert got["ci95"] == pytest.approx([max(0, np.mean(finals) - half), min(1, np.mean(finals) + half)])
    (event,) = point["events"]
    assert event["step"] == 3 and event["event"].startswith("lock_joint")
    assert set(event) == {"event", "label", "step", "before", "after", "plateau", "recovery_steps",
                          "probe"}
    assert event["label"] == "lock r_shoulder_z at 0°"
    per_run = [stats_json(d / "out" / f"{r}.sqlite") for r in point["runs"]]
    assert event["probe"]["ceiling"]["values"] == pytest.approx(
        [s["probe_adaptation"][0]["ceiling"] for s in per_run])
    assert event["probe"]["before"]["values"] == pytest.approx(
        [s["probe_adaptation"][0]["before"]["success_rate"] for s in per_run])
    assert point["final_probe_success_rate"]["values"] == pytest.approx(
        [s["probe"][-1]["success_rate"] for s in per_run])
    assert point["final_probe_success_1cm_rate"]["values"] == pytest.approx(
        [s["probe"][-1]["success_1cm_rate"] for s in per_run])
    plots = cli("report", d / "out", "--out", d / "plots")
    assert plots.returncode == 0, plots.stderr
    # the runs probed: the last probe's accuracy against the arm's motor neurons too
    assert {p.name for p in (d / "plots").iterdir()} == {"success.png", "error.png", "maps.png"}


def test_confidence_intervals():
    m = mean_ci([0.5, 0.7, 0.9])
    assert m["mean"] == pytest.approx(0.7) and m["n"] == 3
    assert m["ci95"] == pytest.approx([0.7 - 4.303 * 0.2 / np.sqrt(3), 0.7 + 4.303 * 0.2 / np.sqrt(3)])
    assert mean_ci([1.0])["ci95"] is None and mean_ci([None, 2.0])["n"] == 1
    assert mean_ci([0.9, 1.0, 1.0], bounds=(0, 1))["ci95"][1] == 1.0
    assert t_975(40) == pytest.approx(2.021, abs=0.002) and t_975(200) == pytest.approx(1.972, abs=0.002)


@pytest.mark.slow
def test_a_killed_or_interrupted_sweep_finishes_when_run_again(swept, tmp_path):
    d, _, found = swept
    for how in (signal.SIGKILL, signal.SIGINT):
        out = tmp_path / how.name
        p = subprocess.Popen(cmd("sweep", d / "sweep.yaml", "--out", out, "--jobs", 2, "--quiet"),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 300
        while time.time() < deadline and p.poll() is None:  # until a run is half-way
            if any(last_step(out / f"{r}.sqlite") >= 3 for r in RUNS):
                break
            time.sleep(0.02)
        assert p.poll() is None, "the sweep should still be running"
        p.send_signal(how)
        _, err = p.communicate(timeout=300)
        if how == signal.SIGINT:
            assert p.returncode == 0, err
        time.sleep(0.5)  # the workers of a killed driver die with it
        again = cli("sweep", d / "sweep.yaml", "--out", out, "--jobs", 2, "--quiet")
        assert again.returncode == 0, again.stderr
        assert digests(out) == found, how.name


@pytest.mark.slow
def test_the_same_sweep_on_ray(swept, tmp_path):
    pytest.importorskip("ray", reason="Ray is part of the test extra: pip install -e '.[test]'")
    d, _, found = swept
    run = cli("sweep", d / "sweep.yaml", "--out", tmp_path / "ray", "--ray", "--jobs", 2, "--quiet")
    assert run.returncode == 0, run.stderr
    assert digests(tmp_path / "ray") == found


@pytest.mark.slow
def test_eval_in_parallel_gives_the_sequential_results(tmp_path):
    args = ("eval", "--quick", "--quiet", "--stage", "arm", "--repeats", 2, "--trials", 50)
    one = cli(*args, "--json", tmp_path / "one.json")
    two = cli(*args, "--jobs", 2, "--json", tmp_path / "two.json")
    on_ray = cli(*args, "--ray", "--jobs", 2, "--json", tmp_path / "ray.json")
    assert one.returncode == two.returncode == on_ray.returncode == 0, (two.stderr, on_ray.stderr)
    a, b, c = (json.loads((tmp_path / n).read_text()) for n in ("one.json", "two.json", "ray.json"))
    for r in a["repeats"] + b["repeats"] + c["repeats"]:
        r.pop("seconds")
    assert a["repeats"] == b["repeats"] == c["repeats"] and a["arm"] == b["arm"] == c["arm"]


def test_ray_missing_says_how_to_install_it(tmp_path):
    (tmp_path / "shim").mkdir()
    (tmp_path / "shim" / "ray.py").write_text("raise ImportError('no ray here')\n")
    (tmp_path / "tiny.yaml").write_text(SCENARIO)
    (tmp_path / "s.yaml").write_text(SWEEP)
    out = cli("sweep", tmp_path / "s.yaml", "--out", tmp_path / "out", "--ray",
              env=dict(os.environ, PYTHONPATH=str(tmp_path / "shim")))
    assert out.returncode == 2
    assert "pip install 'nico-life[ray]'" in one_error_line(out.stderr)


BAD = [
    ("name: s\nscenario: tiny.yaml\nseeds: [1]\ncolour: red\n", 4, "colour: unknown key"),
    ("name: s\nscenario: tiny.yaml\nseeds: [1]\ngrid:\n  schedule.reach_atempts: [1]\n", 5,
     "did you mean 'schedule.reach_attempts'"),
    ("name: s\nscenario: tiny.yaml\nseeds: [1]\ngrid:\n  method: [paper,\n    magic]\n", 6,
     "grid.method[1]: 'magic' is not one of paper, local"),
    ("name: s\nscenario: tiny.yaml\nseeds: [1]\ngrid:\n  schedule.reach_attempts: [3, 0]\n", 5,
     "grid.schedule.reach_attempts[1]: must be positive"),
    ("name: s\nscenario: missing.yaml\nseeds: [1]\n", 2, "no such scenario file"),
    ("name: s\nscenario: tiny.yaml\nseeds: {first: 1}\n", 3, "expected a list of seeds"),
    ("name: s\nscenario: tiny.yaml\nseeds: [1, -2]\n", 3, "seeds[1]: must be >= 0"),
    ("name: s\nscenario: tiny.yaml\n", 1, "seeds: required"),
]


@pytest.mark.parametrize("text,line,needle", BAD)
def test_bad_sweep_files_name_file_and_line(tmp_path, text, line, needle):
    (tmp_path / "tiny.yaml").write_text(SCENARIO)
    with pytest.raises(SweepError) as exc:
        parse_sweep(text, source="s.yaml", base_dir=tmp_path)
    assert any(p.startswith(f"s.yaml:{line}:") and needle in p for p in exc.value.problems), \
        exc.value.problems


def test_a_bad_sweep_file_starts_nothing(tmp_path):
    (tmp_path / "tiny.yaml").write_text(SCENARIO)
    (tmp_path / "s.yaml").write_text(BAD[3][0])
    out = cli("sweep", tmp_path / "s.yaml", "--out", tmp_path / "out")
    assert out.returncode == 2 and "must be positive" in one_error_line(out.stderr)
    assert not (tmp_path / "out").exists()
    seeds = parse_sweep("name: s\nscenario: tiny.yaml\nseeds: {first: 3, count: 4}\n",
                        base_dir=tmp_path).seeds
    assert seeds == (3, 4, 5, 6)
    shutil.rmtree(tmp_path / "out", ignore_errors=True)


def test_a_sweep_of_several_scenarios_names_each_and_checks_each(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "tiny.yaml").write_text(SCENARIO)
    (tmp_path / "other.yaml").write_text(SCENARIO.replace("name: tiny", "name: other"))
    (tmp_path / "a" / "tiny.yaml").write_text(SCENARIO)
    sweep = parse_sweep("name: s\nscenario: [tiny.yaml, other.yaml]\nseeds: [1, 2]\n"
                        "grid:\n  learning: [true, false]\n", base_dir=tmp_path)
    assert len(sweep.runs) == 8 and sweep.grid["scenario"] == ["tiny", "other"]
    assert sweep.runs[0].run_id == "scenario=tiny-learning=True-seed1"
    assert sweep.runs[-1].point == (("scenario", "other"), ("learning", False))
    assert "learning: false" in sweep.runs[-1].scenario_text
    with pytest.raises(SweepError) as exc:
        parse_sweep("name: s\nscenario:\n  - tiny.yaml\n  - a/tiny.yaml\n  - gone.yaml\nseeds: [1]\n",
                    source="s.yaml", base_dir=tmp_path)
    assert any(p.startswith("s.yaml:4: scenario[1]: two scenario files named 'tiny'")
               for p in exc.value.problems), exc.value.problems
    assert any(p.startswith("s.yaml:5: scenario[2]:") and "no such scenario file" in p
               for p in exc.value.problems), exc.value.problems
