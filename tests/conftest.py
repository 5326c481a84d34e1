"""Helpers every test file shares: the command line, a tiny scenario, its uninterrupted run."""

import json
import os
import signal
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import pytest

import nico_life  # noqa: F401  (first: it pins the BLAS kernels before any test loads numpy)

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
EXE = Path(sys.executable).parent / "nico-life"

# a run of the whole loop in ~15 s: small bootstrap, 16 steps, a lock half-way, a probe every 4
TINY = """\
name: tiny
seed: 5
steps: 16
checkpoint_every: 4
workspace: table
world: paper  # its readout, local (the fastest), is the paper's world's
sensing: senses  # ... and its sensing NICO's world's, set alone
method: local
bootstrap: {gaze_iterations: 40, arm_iterations: 40, eye_hand_iterations: 40, epochs: 3}
schedule:
  babble: {gaze: 1, arm: 2, eye_hand: 1}
  replay_epochs: 1
  reach_attempts: 3
experience_capacity: 2000
probe: {every: 4, targets: 12}
events:
  - at: 8
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
"""


def cmd(*args) -> list[str]:
    """The argv of ``nico-life ARGS`` (the console script, or ``python -m`` without one)."""
    return ([str(EXE)] if EXE.exists() else [sys.executable, "-m", "nico_life"]) + [str(a) for a in args]


def cli(*args, timeout=600, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(cmd(*args), capture_output=True, text=True, timeout=timeout, **kw)


def helper_env(**extra) -> dict:
    """The environment for helper scripts in tests/ (importable, and the package found)."""
    path = os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")])
    return dict(os.environ, PYTHONPATH=path, **extra)


def stats_json(db) -> dict:
    out = cli("stats", db, "--json")
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def one_error_line(stderr: str) -> str:
    """The single ``error:`` line a failed command must end with (no traceback)."""
    assert "Traceback" not in stderr, stderr
    errors = [line for line in stderr.strip().splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and stderr.strip().splitlines()[-1] == errors[0], stderr
    return errors[0]


def as_schema_4(db: Path) -> None:
    """Turn a memory back into what schema 4 wrote: its metrics a (step, name, value) row table
    with two indexes, the rows in the order written."""
    import sqlite3

    conn = sqlite3.connect(db)
    conn.executescript("""
        CREATE TABLE old_metrics (step INTEGER NOT NULL, name TEXT NOT NULL, value REAL NOT NULL);
        INSERT INTO old_metrics SELECT v.step, n.name, v.value FROM metric_values v
            JOIN metric_names n ON n.id = v.name ORDER BY v.step, v.name, v.seq;
        DROP VIEW metrics; DROP TABLE metric_values; DROP TABLE metric_names;
        ALTER TABLE old_metrics RENAME TO metrics;
        CREATE INDEX metrics_by_name ON metrics (name, step);
        CREATE INDEX metrics_by_step ON metrics (step);
        UPDATE meta SET value = '4' WHERE key = 'schema_version';""")
    conn.close()


def run_in(d: Path, text: str, *, name: str, db: str) -> tuple:
    """``nico-life run`` of scenario ``text`` (written to ``d/name``) into ``d/db``, which must
    succeed: (scenario path, memory path, its stats, the run)."""
    (d / name).write_text(text)
    run = cli("run", d / name, "--db", d / db)
    assert run.returncode == 0, run.stderr
    return d / name, d / db, stats_json(d / db), run


def run_and_stop_after(scenario: Path, db: Path, *, step: int) -> None:
    """``nico-life run`` of ``scenario`` into ``db``, stopped by SIGTERM once the checkpoint of
    ``step`` is logged (it finishes its step and checkpoints, exit 0)."""
    p = subprocess.Popen(cmd("run", scenario, "--db", db), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    for line in p.stderr:
        if f"checkpoint at step {step}" in line:
            break
    p.send_signal(signal.SIGTERM)
    _, rest = p.communicate(timeout=300)
    assert p.returncode == 0, rest


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    """The tiny scenario and its uninterrupted run: (scenario path, memory path, stats, run)."""
    return run_in(tmp_path_factory.mktemp("tiny"), TINY, name="tiny.yaml", db="ref.db")


TINY_SIMULATOR = TINY.replace("sensing: senses ", "sensing: simulator ")


@pytest.fixture(scope="session")
def tiny_simulator(tmp_path_factory):
    """The tiny scenario as the paper's simulator reports the hand (main's before sensing)."""
    return run_in(tmp_path_factory.mktemp("tiny_simulator"), TINY_SIMULATOR, name="tiny.yaml",
                  db="ref.db")


@contextmanager
def restored_agents(scenario_text: str, db: Path, *, steps: int):
    """An agent that bootstrapped, ran ``steps`` steps and checkpointed into ``db``, and a second
    agent restored from that checkpoint: (first, again); both closed on the way out."""
    from nico_life.agent import Agent
    from nico_life.scenario import parse_scenario
    from nico_life.store import MemoryStore

    sc = parse_scenario(scenario_text)
    with MemoryStore.create(db, scenario=sc.text, seed=sc.seed) as store:
        first = Agent(sc, store)
        first.bootstrap()
        for _ in range(steps):
            first.run_step()
        first.checkpoint()
        with MemoryStore.open(db, writer=False) as reader:
            again = Agent(sc, reader)
        try:
            yield first, again
        finally:
            first.close()
            again.close()
