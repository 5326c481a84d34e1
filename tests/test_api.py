"""nico-life from Python: the README's notebook lines, the API on a memory a daemon writes, its
errors, and the schema document against the live schema."""

import re
import sqlite3
import subprocess
import time

import pytest

from conftest import ROOT, TINY, cmd, stats_json

import nico_life

TINY_SWEEP = """\
name: quick
scenario: ../scenarios/quickstart.yaml
seeds: [1, 2]
grid:
  method: [paper, local]
"""


def _readme_lines() -> str:
    readme = (ROOT / "docs" / "tutorials" / "pandas.md").read_text()
    block = readme.split("<!-- the lines below run as tests/test_api.py::test_the_readme_lines_run -->")[1]
    return block.split("```python\n", 1)[1].split("```", 1)[0]


@pytest.mark.slow
def test_the_readme_lines_run(tmp_path, monkeypatch):
    """The same lines, in a folder whose quickstart is the tiny scenario (for time)."""
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "scenarios" / "quickstart.yaml").write_text(TINY)
    (tmp_path / "sweeps").mkdir()
    (tmp_path / "sweeps" / "quick.yaml").write_text(TINY_SWEEP)
    sweep = subprocess.run(cmd("sweep", "sweeps/quick.yaml", "--out", "quick/", "--jobs", "2"),
                           cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert sweep.returncode == 0, sweep.stderr
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    lines = _readme_lines()
    assert len(lines.strip().splitlines()) <= 10
    scope: dict = {}
    exec(compile(lines, "docs/tutorials/pandas.md", "exec"), scope)
    probe, curves = scope["probe"], scope["curves"]
    assert list(probe["step"]) == [0, 4, 8, 12, 16]
    assert probe["ceiling"].iloc[-1] < 1.0, "the tiny scenario locks the shoulder at step 8"
    assert set(curves.columns) == {("paper", 1), ("paper", 2), ("local", 1), ("local", 2)}
    mem = scope["mem"]
    assert mem.stats()["digest"] == stats_json(tmp_path / "quickstart-py.db")["digest"]


def test_errors_are_one_line(tmp_path):
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"not a database at all" * 100)
    for target in (junk, tmp_path / "missing.db"):
        with pytest.raises(nico_life.StoreError) as exc:
            nico_life.open(target)
        assert "\n" not in str(exc.value) and str(target) in str(exc.value)
    bad = tmp_path / "bad.yaml"
    bad.write_text(TINY.replace("steps: 16", "steps: -1"))
    with pytest.raises(nico_life.ScenarioError, match="steps: must be positive"):
        nico_life.run(bad, tmp_path / "x.db")
    assert not (tmp_path / "x.db").exists()
    with pytest.raises(nico_life.StoreError, match="not a sweep's folder"):
        nico_life.open_sweep(tmp_path)


@pytest.mark.slow
def test_run_resume_and_read_while_a_daemon_writes(tmp_path):
    scenario = tmp_path / "tiny.yaml"
    scenario.write_text(TINY)
    mem = nico_life.run(scenario, tmp_path / "a.db", steps=4)
    assert mem.stats()["step"] == 4 and list(mem.probe()["step"]) == [0, 4]
    with pytest.raises(nico_life.StoreError, match="already exists"):
        nico_life.run(scenario, tmp_path / "a.db")
    mem = nico_life.resume(tmp_path / "a.db", steps=2)
    assert mem.stats()["step"] == 6
    assert mem.scenario.name == "tiny" and mem.metrics("reach_error_cm")["step"].max() == 5
    # a daemon writes a memory; the API reads it as it goes
    db = tmp_path / "live.db"
    daemon = subprocess.Popen(cmd("run", scenario, "--db", db, "--quiet"),
                              stderr=subprocess.PIPE, text=True)
    try:
        seen = set()
        while daemon.poll() is None:
            if db.exists():
                try:
                    live = nico_life.open(db)
                    seen.add(len(live.probe()))
                    live.metrics()
                except nico_life.StoreError as exc:  # only before the first checkpoint
                    assert "no checkpoint" in str(exc) or "no such" in str(exc), exc
            time.sleep(0.05)
        assert daemon.returncode == 0, daemon.stderr.read()
    finally:
        daemon.kill()
    live = nico_life.open(db)
    assert len(live.probe()) == 5 and len(seen) >= 2, seen
    events = live.events()
    assert list(events["label"]) == ["lock r_shoulder_z at 0°"] and events["step"][0] == 8
    with live.agent() as agent:
        assert agent.step == 16 and agent.body.locked() == {"r_shoulder_z": 0.0}


def test_the_schema_document_matches_the_schema(tmp_path):
    from nico_life.store import MemoryStore

    MemoryStore.create(tmp_path / "m.db", scenario=TINY, seed=5).close()
    conn = sqlite3.connect(tmp_path / "m.db")
    live = {t: [(c[1], c[2]) for c in conn.execute(f"PRAGMA table_info({t})")]
            for (t,) in conn.execute("SELECT name FROM sqlite_master WHERE type IN ('table', 'view')")}
    version = conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()[0]
    conn.close()
    doc = (ROOT / "docs" / "schema.md").read_text()
    assert f"(version {version})" in doc
    documented = {}
    for section in re.split(r"^### ", doc, flags=re.M)[1:]:
        name = re.match(r"`(\w+)`", section).group(1)
        documented[name] = re.findall(r"^\| `(\w+)` \| (\w+) \|", section, flags=re.M)
    assert documented == live


@pytest.mark.slow
def test_ctrl_c_stops_after_the_step_with_a_checkpoint(tmp_path):
    import signal
    import sys

    scenario = tmp_path / "long.yaml"  # long enough that Ctrl-C lands in the middle
    scenario.write_text(TINY.replace("steps: 16", "steps: 400"))
    db = tmp_path / "m.db"
    script = f"import nico_life\nnico_life.run({str(scenario)!r}, {str(db)!r})\nprint('returned')\n"
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 300
        while time.time() < deadline and proc.poll() is None:
            if db.exists() and (stats_json(db)["step"] or 0) >= 4:
                break
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0 and "returned" in out, (proc.returncode, err)
    assert "finishing the current step" in err
    stopped = stats_json(db)
    assert 4 <= stopped["step"] < 400, "stopped after a step"
    assert stopped["checkpoints"]["last"]["step"] == stopped["step"], "with a checkpoint"
    assert nico_life.resume(db, steps=2).stats()["step"] == stopped["step"] + 2


def test_a_memory_not_written_by_an_agent_is_one_line(tmp_path):
    from nico_life.store import MemoryStore

    with MemoryStore.create(tmp_path / "m.db", scenario=TINY, seed=5) as st:
        st.checkpoint(3, state={"something": 1})
    with pytest.raises(nico_life.StoreError, match="not an agent's memory") as exc:
        nico_life.resume(tmp_path / "m.db")
    assert "\n" not in str(exc.value)
