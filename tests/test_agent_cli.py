"""The daemon end to end from the command line: run, stats, report, kill and resume."""

import json
import signal
import subprocess
import time

import numpy as np
import pytest

from conftest import TINY, cli, cmd, one_error_line, run_and_stop_after, stats_json

pytestmark = pytest.mark.slow


def test_run_stats_and_report(tiny, tmp_path):
    scenario, db, s, run = tiny
    assert "lock_joint" in run.stderr and "checkpoint at step 16" in run.stderr
    assert s["step"] == 16 and s["checkpoints"]["count"] == 5
    assert set(s["maps"]) == {"gaze_sensory", "gaze_motor", "arm_sensory", "arm_motor",
                              "eye_hand_head"}
    assert set(s["associations"]) == {"gaze", "arm", "eye_hand"}
    assert all(m["neurons"] >= m["connected"] > 0 for m in s["maps"].values())
    (entry,) = s["adaptation"]
    assert entry["step"] == 8 and entry["event"].startswith("lock_joint")
    for window in ("before", "after", "plateau"):
        assert 0 <= entry[window]["success_rate"] <= 1 and entry[window]["median_cm"] > 0
    assert [p["step"] for p in s["probe"]] == [0, 4, 8, 12, 16]
    for p in s["probe"]:  # within 1 cm beside the paper's 3 cm: never more
        assert 0 <= p["success_1cm_rate"] <= p["success_rate"] <= 1
    for window in ("before", "after", "plateau"):
        assert entry[window]["success_1cm_rate"] <= entry[window]["success_rate"]
    # proprioception has seen the locked shoulder not follow its commands
    assert list(s["joints"]["stuck"]) == ["r_shoulder_z"]
    assert abs(s["joints"]["stuck"]["r_shoulder_z"]) < 0.5
    assert [p["ceiling"] for p in s["probe"]][:3] == [1.0, 1.0, 1.0], "the whole arm, then..."
    assert all(p["ceiling"] < 1.0 for p in s["probe"][3:]), "... the locked one"
    (probed,) = s["probe_adaptation"]
    assert probed["before"]["step"] == 8 and probed["after"]["step"] == 12
    assert probed["ceiling"] == s["probe"][-1]["ceiling"]
    assert probed["plateau_vs_ceiling"] == pytest.approx(
        probed["plateau"]["success_rate"] / probed["ceiling"])
    human = cli("stats", db)
    assert human.returncode == 0 and "arm_sensory" in human.stdout and "adaptation" in human.stdout
    assert "adaptation on the probe" in human.stdout and "within 1 cm" in human.stdout
    assert "arm joints: stuck r_shoulder_z at 0.0°" in human.stdout
    rep = cli("report", db, "--out", tmp_path / "plots")
    assert rep.returncode == 0, rep.stderr
    assert rep.stdout.splitlines()[0].endswith("scene.png"), "a report starts with the robot"
    for name in ("scene.png", "probe.png", "reaching.png", "neurons.png", "figure3_arm_map.png"):
        png = tmp_path / "plots" / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    unprobed = tmp_path / "unprobed.yaml"
    unprobed.write_text(TINY.replace("probe: {every: 4, targets: 12}", "probe: {every: 0}"))
    quiet = cli("run", unprobed, "--db", tmp_path / "q.db", "--quiet")
    assert quiet.returncode == 0 and quiet.stderr.strip() == ""
    q = stats_json(tmp_path / "q.db")
    assert q["probe"] == [], "probe every 0: no probe"
    assert q["digest"] == s["digest"], "same seed, same memory: probes learn nothing"


def test_kill_and_resume_gives_the_same_memory(tmp_path):
    # long enough that the run is still going after the checks below (a step of the tiny
    # scenario takes 0.1-0.2 s, the checks a few seconds; the assertion before the kill says so)
    steps = 100
    scenario = tmp_path / "longer.yaml"
    scenario.write_text(TINY.replace("steps: 16", f"steps: {steps}"))
    ref = cli("run", scenario, "--db", tmp_path / "ref.db", "--quiet")
    assert ref.returncode == 0, ref.stderr
    ref = stats_json(tmp_path / "ref.db")
    db = tmp_path / "killed.db"
    rng = np.random.default_rng(11)
    p = subprocess.Popen(cmd("run", scenario, "--db", db, "--quiet"), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    # stats work while the run writes, and a second writer is refused
    seen = []
    while p.poll() is None and (not seen or seen[-1] < 4):
        if db.exists():
            out = cli("stats", db, "--json")
            if out.returncode == 0 and json.loads(out.stdout)["step"] is not None:
                seen.append(json.loads(out.stdout)["step"])
        time.sleep(0.2)
    assert p.poll() is None, "the run should still be going"
    assert seen == sorted(seen) and seen[-1] >= 4
    second = cli("resume", db, "--quiet")
    assert second.returncode == 2 and "another nico-life process" in second.stderr
    again = cli("run", scenario, "--db", db)
    assert again.returncode == 2 and "already exists" in again.stderr
    time.sleep(rng.uniform(0.0, 1.0))
    assert p.poll() is None, "the run ended before the kill: make it longer"
    p.send_signal(signal.SIGKILL)
    p.wait()
    killed_at = stats_json(db)["step"]
    assert killed_at < steps
    resumed = cli("resume", db, "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    final = stats_json(db)
    assert final["step"] == steps
    assert final["digest"] == ref["digest"]
    assert final["probe"] == ref["probe"] and len(ref["probe"]) == steps // 4 + 1, \
        "probes survive the kill"


def test_sigterm_finishes_the_step_and_checkpoints(tiny, tmp_path):
    scenario, _, ref, _ = tiny
    db = tmp_path / "term.db"
    run_and_stop_after(scenario, db, step=4)
    stopped = stats_json(db)["step"]
    assert 4 <= stopped < 16, "stopped early, after a final checkpoint"
    assert cli("resume", db, "--steps", 2, "--quiet").returncode == 0
    assert stats_json(db)["step"] == stopped + 2
    assert cli("resume", db, "--quiet").returncode == 0
    assert stats_json(db)["digest"] == ref["digest"]


def test_resume_and_stats_of_bad_files_exit_2(tmp_path):
    junk = tmp_path / "junk.db"
    junk.write_text("not a database" * 20)
    for args in (("resume", junk), ("stats", junk), ("stats", tmp_path / "missing.db"),
                 ("report", junk, "--out", tmp_path / "o")):
        out = cli(*args)
        assert out.returncode == 2, args
        one_error_line(out.stderr)
        assert len(out.stderr.strip().splitlines()) == 1
    assert junk.read_text() == "not a database" * 20


def test_target_region_and_sensor_noise_events(tmp_path):
    from nico_life.agent import Agent
    from nico_life.scenario import parse_scenario
    from nico_life.store import MemoryStore

    text = TINY.replace("steps: 16", "steps: 6").split("events:")[0] + """events:
  - at: 2
    target_region: {center_cm: [36, -20, 80], radius_cm: 6}
  - at: 3
    sensor_noise: {pixels: 0.5}
"""
    sc = parse_scenario(text)
    with MemoryStore.create(tmp_path / "ev.db", scenario=text, seed=sc.seed) as store:
        agent = Agent(sc, store)
        agent.bootstrap()
        while agent.step < 4:
            agent.run_step()
        targets = agent._targets(20)
        assert np.all(np.linalg.norm(targets - [36, -20, 80], axis=1) <= 6)
        assert agent.eye.noise_px == 0.5
        agent.checkpoint()
        agent.close()
        assert [k for _, k, _ in store.events()] == ["target_region", "sensor_noise"]
    with MemoryStore.open(tmp_path / "ev.db") as store:  # the region and the noise survive a resume
        again = Agent(sc, store)
        assert again.target_region == {"center_cm": [36.0, -20.0, 80.0], "radius_cm": 6.0}
        assert again.eye.noise_px == 0.5 and again.step == 4
        again.close()
