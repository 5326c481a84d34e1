"""Snapshots, verify, restore and forks, from the command line with real files: a life is not lost
to one bad sector, and can branch."""

import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

from conftest import TINY, cli, cmd, helper_env, one_error_line, run_in, stats_json
from nico_life.store.snapshots import SnapshotFolder, kept_steps

SNAPPED = TINY + "snapshots: {every: 4, keep: 3}\n"


def test_which_snapshots_are_kept_newest_and_one_a_decade():
    steps = list(range(500, 100_001, 500))
    assert kept_steps(steps, every=500, keep=5) == \
        {98_000, 98_500, 99_000, 99_500, 100_000, 5_000, 50_000}
    assert kept_steps([4, 8, 12, 16], every=4, keep=3) == {8, 12, 16}
    assert kept_steps([4, 8, 12, 40, 44], every=4, keep=1) == {44, 40}, "the newest <= 40"
    assert kept_steps([], every=4, keep=3) == set()


@pytest.fixture(scope="module")
def snapped(tmp_path_factory):
    """The tiny run with a snapshot every 4 steps (3 kept): (folder, memory, its stats)."""
    d = tmp_path_factory.mktemp("snapped")
    _, memory, stats, run = run_in(d, SNAPPED, name="snapped.yaml", db="life.sqlite")
    assert "snapshot of step 16" in run.stderr
    return d, memory, stats


def copy_life(snapped, to) -> "os.PathLike":
    """A copy of the snapped memory and its snapshots under ``to`` (life.sqlite)."""
    d, memory, _ = snapped
    to.mkdir(exist_ok=True)
    shutil.copy(memory, to / "life.sqlite")
    shutil.copytree(d / "life.sqlite.snapshots", to / "life.sqlite.snapshots")
    return to / "life.sqlite"


@pytest.fixture(scope="module")
def at_24(snapped, tmp_path_factory):
    """The digest of the snapped life, never damaged, resumed to step 24."""
    life = copy_life(snapped, tmp_path_factory.mktemp("undamaged"))
    assert cli("resume", life, "--steps", 8, "--quiet").returncode == 0
    return stats_json(life)["digest"]


def test_snapshots_are_memories_and_move_nothing_learnt(snapped, tiny):
    _, memory, st = snapped
    assert st["digest"] == tiny[2]["digest"], "a snapshot is a copy: learning is as without them"
    assert [s["step"] for s in st["snapshots"]] == [8, 12, 16]
    for snap in SnapshotFolder(memory).list():
        out = cli("verify", snap.path)
        assert out.returncode == 0, out.stdout
        assert "recomputed from the rows = stored" in out.stdout
        assert f"checkpoint  step {snap.step}, state and checkpoint rows agree" in out.stdout
    assert not list(SnapshotFolder(memory).folder.glob("*.partial"))
    out = cli("stats", memory)
    assert "snapshots: 3: step 8" in out.stdout
    oldest = SnapshotFolder(memory).path_of(8)
    plots = cli("report", oldest, "--out", memory.parent / "plots")
    assert plots.returncode == 0, plots.stderr
    assert list(plots.stdout.split()) and not oldest.with_name(oldest.name + "-wal").exists(), \
        "read, never written"


def _overwrite_pages(path):
    size = path.stat().st_size
    with open(path, "r+b") as fh:
        fh.seek(size // 2)
        fh.write(os.urandom(4096))


def _truncate(path):
    with open(path, "r+b") as fh:
        fh.truncate(path.stat().st_size // 3)


@pytest.mark.slow
@pytest.mark.parametrize("damage, step", [(_overwrite_pages, None), (_truncate, 12)])
def test_damage_is_named_and_restore_then_resume_gives_the_undamaged_digest(
        snapped, at_24, tmp_path, damage, step):
    life = copy_life(snapped, tmp_path)
    damage(life)
    for args in (("stats", life), ("resume", life)):
        out = cli(*args)
        assert out.returncode == 2
        line = one_error_line(out.stderr)
        assert "newest good snapshot is of step 16" in line and f"nico-life restore {life}" in line
    out = cli("verify", life)
    assert out.returncode == 2 and "FAIL" in out.stdout and "nico-life restore" in out.stdout
    out = cli("restore", life, *(("--step", step) if step else ()))
    assert out.returncode == 0, out.stderr
    aside = list(tmp_path.glob("life.sqlite.damaged-*"))
    assert [p for p in aside if not p.name.endswith(("-wal", "-shm"))], "the damaged file is kept"
    assert stats_json(life)["step"] == (step or 16)
    assert cli("resume", life, "--steps", 24 - (step or 16), "--quiet").returncode == 0
    assert stats_json(life)["digest"] == at_24


_DIE_WITH_CHECKPOINTS_IN_THE_WAL = """
import os, sys
from nico_life.agent import Agent
from nico_life.agent.state import stored_scenario
from nico_life.store import MemoryStore
st = MemoryStore.open(sys.argv[1])
st._folder.stop()  # nothing folds the WAL into the file: every checkpoint stays in it
st._folder = None
agent = Agent(stored_scenario(st), st)
for _ in range(4):
    agent.run_step()
os._exit(0)  # dies without closing: the checkpoint of step 20 is only in the WAL
"""


@pytest.mark.slow
def test_a_deleted_wal_loses_only_its_checkpoints_and_restore_brings_them_back(
        snapped, at_24, tmp_path):
    life = copy_life(snapped, tmp_path)
    run = subprocess.run([sys.executable, "-c", _DIE_WITH_CHECKPOINTS_IN_THE_WAL, str(life)],
                         env=helper_env(), capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    wal = life.with_name(life.name + "-wal")
    assert wal.stat().st_size > 0, "the WAL holds committed checkpoints"
    wal.unlink()
    life.with_name(life.name + "-shm").unlink(missing_ok=True)
    out = cli("verify", life)
    assert out.returncode == 0, out.stdout  # what the file holds is whole, only older
    assert stats_json(life)["step"] == 16
    assert [s["step"] for s in stats_json(life)["snapshots"]][-1] == 20
    assert cli("restore", life).returncode == 0
    assert cli("resume", life, "--steps", 4, "--quiet").returncode == 0
    assert stats_json(life)["digest"] == at_24


def test_a_fork_without_a_scenario_ends_as_its_parent(snapped, tmp_path):
    _, memory, st = snapped
    made = cli("fork", memory, tmp_path / "again.sqlite", "--step", 12)
    assert made.returncode == 0, made.stderr
    assert "a fork of" in made.stdout and "at step 12" in made.stdout
    fork = stats_json(tmp_path / "again.sqlite")
    assert fork["step"] == 12 and fork["fork"]["step"] == 12
    assert fork["fork"]["parent"] == str(memory.resolve())
    assert cli("resume", tmp_path / "again.sqlite", "--quiet").returncode == 0
    assert stats_json(tmp_path / "again.sqlite")["digest"] == st["digest"]


def test_a_fork_with_another_future_diverges_only_after_its_step(snapped, tmp_path):
    _, memory, st = snapped
    later = tmp_path / "later.yaml"  # the shoulder locks at step 10 instead of 8
    later.write_text(SNAPPED.replace("- at: 8", "- at: 10"))
    made = cli("fork", memory, tmp_path / "later.sqlite", "--step", 8, "--scenario", later)
    assert made.returncode == 0, made.stderr
    assert cli("resume", tmp_path / "later.sqlite", "--quiet").returncode == 0
    parent, child = stats_json(memory), stats_json(tmp_path / "later.sqlite")
    assert child["digest"] != parent["digest"]
    before = lambda s: [p for p in s["probe"] if p["step"] <= 8]  # noqa: E731
    assert before(child) == before(parent) and len(before(child)) == 3  # probes at 0, 4, 8
    assert [p for p in child["probe"] if p["step"] > 8] != [p for p in parent["probe"] if p["step"] > 8]


def test_bad_forks_and_restores_are_one_line_and_write_nothing(snapped, tmp_path):
    _, memory, _ = snapped
    other_seed = tmp_path / "seed6.yaml"
    other_seed.write_text(SNAPPED.replace("seed: 5", "seed: 6"))
    earlier = tmp_path / "earlier.yaml"  # the lock at step 6 < 12: the past differs
    earlier.write_text(SNAPPED.replace("- at: 8", "- at: 6"))
    new = tmp_path / "new.sqlite"
    cases = [(("fork", memory, new, "--step", 5), "no snapshot of step 5 (snapshots: 8, 12, 16"),
             (("fork", memory, new, "--step", 12, "--scenario", other_seed),
              "its past differs: seed 6 (the parent's: 5)"),
             (("fork", memory, new, "--step", 12, "--scenario", earlier),
              "events before step 12: lock_joint at 6 (the parent's: lock_joint at 8)"),
             (("fork", memory, new), "its last step is 15, before the fork's step 16"),
             (("fork", memory, memory), "already exists"),
             (("restore", tmp_path / "none.sqlite"), "no sound snapshot"),
             (("restore", memory, "--step", 3), "no snapshot of step 3")]
    before = memory.read_bytes()
    for args, message in cases:
        out = cli(*args)
        assert out.returncode == 2, (args, out.stdout, out.stderr)
        assert message in one_error_line(out.stderr), (args, out.stderr)
        assert not new.exists() and not (tmp_path / "none.sqlite").exists()
    assert memory.read_bytes() == before


_KILLED_MID_COPY = """
import os, signal, sqlite3, sys
from pathlib import Path
from nico_life.store.snapshots import copy_consistent

class KillMidway:  # the writer's connection, whose copy is killed after its first page
    def __init__(self, conn):
        self.conn = conn
    def backup(self, target):
        self.conn.backup(target, pages=1,
                         progress=lambda *_: os.kill(os.getpid(), signal.SIGKILL))

conn = sqlite3.connect(sys.argv[1])
copy_consistent(KillMidway(conn), Path(sys.argv[2]))
"""


@pytest.mark.slow
def test_a_kill_mid_snapshot_leaves_no_half_snapshot(snapped, tmp_path):
    life = copy_life(snapped, tmp_path)
    folder = SnapshotFolder(life)
    dest = folder.path_of(20)
    run = subprocess.run([sys.executable, "-c", _KILLED_MID_COPY, str(life), str(dest)],
                         env=helper_env(), capture_output=True, text=True)
    assert run.returncode == -signal.SIGKILL
    assert not dest.exists() and [s.step for s in folder.list()] == [8, 12, 16]
    assert cli("resume", life, "--steps", 4, "--quiet").returncode == 0  # snapshots step 20
    assert [s.step for s in folder.list()] == [12, 16, 20]
    assert not list(folder.folder.glob("*.partial")), "the next snapshot clears the leftover"
    assert cli("verify", folder.path_of(20)).returncode == 0


@pytest.mark.slow
def test_readers_read_while_the_writer_snapshots(tmp_path):
    sc = tmp_path / "often.yaml"  # a snapshot after every step, until stopped
    sc.write_text(SNAPPED.replace("checkpoint_every: 4", "checkpoint_every: 1")
                  .replace("steps: 16", "steps: null")
                  .replace("snapshots: {every: 4, keep: 3}", "snapshots: {every: 1, keep: 1000}"))
    life = tmp_path / "life.sqlite"
    writer = subprocess.Popen(cmd("run", sc, "--db", life, "--quiet"), stderr=subprocess.PIPE,
                              text=True)
    watch = None
    looks, deadline = 0, time.monotonic() + 300
    try:
        while looks < 3 and time.monotonic() < deadline and writer.poll() is None:
            if life.exists() and stats_json(life)["step"] is not None:
                if watch is None:
                    watch = subprocess.Popen(cmd("watch", life, "--every", "0.2"),
                                             stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                             text=True)
                snaps = SnapshotFolder(life).list()
                if snaps:  # the newest snapshot, read while the next ones are made
                    assert stats_json(snaps[-1].path)["step"] == snaps[-1].step
                    looks += 1
            time.sleep(0.1)
    finally:
        writer.send_signal(signal.SIGTERM)  # finishes its step, checkpoints, exits 0
        writer.wait(timeout=120)
        out, err = watch.communicate(timeout=60) if watch is not None else ("", "")
    assert writer.returncode == 0, writer.stderr.read()
    assert looks == 3 and watch.returncode == 0, err
    assert "step" in out
    last = stats_json(life)["step"]
    steps = [s.step for s in SnapshotFolder(life).list()]
    assert steps == list(range(1, last + 1))
    for step in sorted({1, last // 2, last}):
        verified = cli("verify", SnapshotFolder(life).path_of(step))
        assert verified.returncode == 0, verified.stdout


def _fork_sweep(d, memory, *, step: int, grid: str):
    """A sweep file (with its base scenario, the snapped one) forking ``memory`` at ``step``."""
    (d / "base.yaml").write_text(SNAPPED)
    sweep = d / "sweep.yaml"
    sweep.write_text(f"name: lock-steps\nscenario: base.yaml\nfrom: {memory}\nstep: {step}\n"
                     f"seeds: [5]\ngrid:\n{grid}")
    return sweep


@pytest.mark.slow
def test_a_sweep_from_a_fork_point_shares_the_past_and_learns_as_a_whole_run(snapped, tmp_path):
    _, memory, _ = snapped
    sweep = _fork_sweep(tmp_path, memory, step=8, grid="  events[0].at: [9, 12]\n")
    out = cli("sweep", sweep, "--out", tmp_path / "out", "--jobs", 2, "--quiet")
    assert out.returncode == 0, out.stderr
    runs = {p.name: stats_json(p) for p in sorted((tmp_path / "out").glob("*.sqlite"))}
    assert sorted(runs) == ["at=12-seed5.sqlite", "at=9-seed5.sqlite"]
    assert all(r["fork"] == {"parent": str(memory.resolve()), "step": 8} for r in runs.values())
    # the shared past plus the run's own future is the life a whole run of it lives
    whole = tmp_path / "whole.yaml"
    whole.write_text(SNAPPED.replace("- at: 8", "- at: 12"))
    assert cli("run", whole, "--db", tmp_path / "whole.sqlite", "--quiet").returncode == 0
    assert runs["at=12-seed5.sqlite"]["digest"] == stats_json(tmp_path / "whole.sqlite")["digest"]
    assert runs["at=9-seed5.sqlite"]["digest"] != runs["at=12-seed5.sqlite"]["digest"]


def test_a_sweep_from_a_missing_fork_point_is_refused_at_its_line(snapped, tmp_path):
    _, memory, _ = snapped
    sweep = _fork_sweep(tmp_path, memory, step=5,
                        grid="  events[0].at: [9, 12]\n  events[1].at: [3]\n")
    out = cli("sweep", sweep, "--out", tmp_path / "out", "--quiet")
    assert out.returncode == 2 and not (tmp_path / "out").exists()
    assert f"{sweep}:3: from: " in out.stderr and "no snapshot of step 5" in out.stderr
    assert f"{sweep}:8: grid.events[1].at: the scenario has no such event field" in out.stderr


@pytest.mark.slow
def test_restore_refuses_while_a_writer_runs(snapped, tmp_path):
    life = copy_life(snapped, tmp_path)
    writer = subprocess.Popen(cmd("resume", life, "--steps", 1000, "--quiet"),
                              stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while stats_json(life)["step"] == 16 and time.monotonic() < deadline:
            time.sleep(0.2)  # the writer holds its lock once it has checkpointed a step
        before = life.read_bytes()
        out = cli("restore", life)
        assert out.returncode == 2
        assert f"process {writer.pid} is writing this memory" in one_error_line(out.stderr)
        assert not list(tmp_path.glob("life.sqlite.damaged-*")), "nothing moved aside"
    finally:
        writer.send_signal(signal.SIGTERM)
        writer.wait(timeout=120)
    assert writer.returncode == 0, writer.stderr.read()
    assert len(before) > 0 and stats_json(life)["step"] > 16


def test_a_sweep_step_without_from_is_refused_at_its_line(tmp_path):
    (tmp_path / "base.yaml").write_text(SNAPPED)
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("name: s\nscenario: base.yaml\nstep: 8\nseeds: [5]\n")
    out = cli("sweep", sweep, "--out", tmp_path / "out", "--quiet")
    assert out.returncode == 2 and not (tmp_path / "out").exists()
    assert f"{sweep}:3: step: a fork's step needs `from: MEMORY`" in one_error_line(out.stderr)
