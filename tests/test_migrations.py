"""Schema upgrades: a memory written by schema 1 (tests/data/schema1.db, written by nico-life
0.1.0 before the skill shape: the scenario below, 4 steps, a shoulder lock at step 1, eye noise at
step 3) opens, upgrades in one transaction and resumes; a newer schema is refused."""

import shutil
import sqlite3

import numpy as np
import pytest

from conftest import TESTS, as_schema_4, cli, one_error_line, stats_json
from pinned import assert_pinned
from nico_life.store import SCHEMA_VERSION, MemoryStore, StoreError, stats
from nico_life.store import migrations

SCHEMA_1 = TESTS / "data" / "schema1.db"
# what nico-life 0.1.0 reported for that file
SCHEMA_1_DIGEST = "b0be5cd01e97a5f56270d80b7018f6df6b9d0e8b00e6df52afc341641024afbc"
# what this code makes of it in 3 more steps (0.1.0 itself resumed it to afa1febf...; lifelong
# practice has since changed: on the table the ball is put down and looked at (4cf0ce4d...); the
# body: 4 ms physics steps, a move settled at 0.05 rad/s, eyes that draw fewer facets
# (dc3b7f9f...); then 8 ms steps, walls instead of a skybox, compiled readouts and kinematics,
# arm poses from pools, a move settled at 0.03 rad/s; then one random stream per component; then
# issue 20's adaptation: surprise turnovers, put-downs at the table's height, aimed practice,
# inverse restarts). Pinned per platform (tests/pinned.py):
SCHEMA_1_RESUMED_DIGESTS = {
    "x86_64-v3 blas=Haswell numpy=2.4 mujoco=4.1 cpu=AMD EPYC":
        "8aefef2c191a616e141a799fc4a3f2864073eaacc33ac639a84379df19620923",
    # measured with the code of cac5d8b and of 92a911c too: the same
    "x86_64-v4 blas=Haswell numpy=2.4 mujoco=4.2 cpu=AMD EPYC":
        "0d1fc78d917df65ddc9b8dc0f587d6a08157cdcc7707614dfd08941336fb57c8",
}


def schema_of(db) -> int:
    conn = sqlite3.connect(db)
    try:
        return int(conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()[0])
    finally:
        conn.close()


@pytest.fixture
def old(tmp_path):
    db = tmp_path / "old.db"
    shutil.copy(SCHEMA_1, db)
    return db


def test_a_reader_sees_the_old_memory_upgraded_and_leaves_the_file_alone(old):
    before = old.read_bytes()
    s = stats(old)
    assert s["schema_version"] == 1 and s["step"] == 4 and s["digest"] == SCHEMA_1_DIGEST
    with MemoryStore.open(old, writer=False) as st:
        assert st.upgraded_from == 1
        exp = st.restore_experience("eye_hand", rng=np.random.default_rng(0))
        assert exp.layout.names == ("hand_cm", "arm_deg", "head_deg") and len(exp) > 0
        assert set(st.state()["skills"]["arm"]["health"]) == {"ratios", "angle"}
    assert old.read_bytes() == before


def test_a_writer_upgrades_the_file_in_one_transaction(old):
    with MemoryStore.open(old) as st:
        assert st.upgraded_from == 1
        state = st.state()
    assert schema_of(old) == SCHEMA_VERSION
    assert "health" not in state and "ratios" in state["skills"]["arm"]["health"]
    conn = sqlite3.connect(old)
    layouts = dict(conn.execute("SELECT skill, layout FROM experience_sets"))
    conn.close()
    assert layouts == {"gaze": '[["ball_px", 2], ["head_change_deg", 2]]',
                       "arm": '[["hand_cm", 3], ["arm_deg", 4]]',
                       "eye_hand": '[["hand_cm", 3], ["arm_deg", 4], ["head_deg", 2]]'}
    s = stats(old)
    assert s["schema_version"] == SCHEMA_VERSION and s["digest"] == SCHEMA_1_DIGEST


def test_a_failed_upgrade_leaves_the_file_as_it_was(old, monkeypatch):
    real = migrations.MIGRATIONS[1]

    def half_then_fail(conn):
        real(conn)
        raise sqlite3.OperationalError("disk I/O error")

    monkeypatch.setitem(migrations.MIGRATIONS, 1, half_then_fail)
    before = stats(old)
    with pytest.raises(StoreError, match="upgrading from schema 1 failed") as exc:
        MemoryStore.open(old)
    assert "\n" not in str(exc.value) and str(old) in str(exc.value)
    assert schema_of(old) == 1 and stats(old) == before
    monkeypatch.undo()
    MemoryStore.open(old).close()  # the lock was released; the real step upgrades it
    assert schema_of(old) == SCHEMA_VERSION


def test_an_unknown_step_is_refused(old, monkeypatch):
    monkeypatch.delitem(migrations.MIGRATIONS, 1)
    with pytest.raises(StoreError, match="no upgrade from schema 1"):
        MemoryStore.open(old)
    assert schema_of(old) == 1


@pytest.mark.slow
def test_the_old_memory_resumes_deterministically(old, tmp_path):
    out = cli("resume", old, "--steps", 3)
    assert out.returncode == 0, out.stderr
    assert "upgraded from schema 1" in out.stderr
    resumed = stats_json(old)
    assert resumed["step"] == 7 and resumed["schema_version"] == SCHEMA_VERSION
    # resuming is deterministic: another copy of the file resumes to the same memory
    again = tmp_path / "again.db"
    shutil.copy(SCHEMA_1, again)  # the committed file itself is never opened
    assert cli("resume", again, "--steps", 3, "--quiet").returncode == 0
    assert stats_json(again)["digest"] == resumed["digest"]
    assert_pinned(resumed["digest"], SCHEMA_1_RESUMED_DIGESTS, what="schema1.db resumed")
    assert resumed["experience"]["eye_hand"] > 0 and resumed["probe"] == []


def test_a_newer_schema_is_refused_in_one_line(old):
    conn = sqlite3.connect(old)
    conn.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'", (str(SCHEMA_VERSION + 1),))
    conn.commit()
    conn.close()
    before = old.read_bytes()
    for args in (("resume", old), ("stats", old)):
        out = cli(*args)
        assert out.returncode == 2
        assert "newer nico-life" in one_error_line(out.stderr)
    assert old.read_bytes() == before


SCHEMA_2 = TESTS / "data" / "schema2.db"
# tests/data/schema2.db: written at adc74f9 (schema 2: one generator for every random choice),
# the scenario of tests/data/schema2.yaml, 4 steps; what that code and this one both make of it
# in 3 more steps (an old memory keeps drawing from its one generator: it resumes as it ran)
SCHEMA_2_RESUMED_DIGESTS = {
    "x86_64-v3 blas=Haswell numpy=2.4 mujoco=4.1 cpu=AMD EPYC":
        "38057899425f10516335a28f3751b4677ba75fa0ae7970d970bfc5d325146154",
    # measured with the code of cac5d8b and of 92a911c too: the same
    "x86_64-v4 blas=Haswell numpy=2.4 mujoco=4.2 cpu=AMD EPYC":
        "0e3f2e978230e51d13ff5cb9685ac384626ef19dab1cce3c17114fe409ed97a2",
}


@pytest.mark.slow
def test_a_schema_2_memory_upgrades_to_the_typed_state_and_resumes_as_it_ran(tmp_path):
    from nico_life.agent.state import AgentState

    db = tmp_path / "two.db"
    shutil.copy(SCHEMA_2, db)
    with MemoryStore.open(db) as st:
        assert st.upgraded_from == 2
        state = AgentState.from_rows(st.state())
    assert state.single_stream and state.next_step == 4 and state.locks == {"r_shoulder_z": 0.0}
    assert state.poses is not None and set(state.skills) == {"gaze", "arm", "eye_hand"}
    out = cli("resume", db, "--steps", 3, "--quiet")
    assert out.returncode == 0, out.stderr
    resumed = stats_json(db)
    assert resumed["step"] == 7 and resumed["schema_version"] == SCHEMA_VERSION
    assert_pinned(resumed["digest"], SCHEMA_2_RESUMED_DIGESTS, what="schema2.db resumed")


def test_a_schema_4_memory_keeps_its_metrics_clustered_by_name_and_resumes(tiny, tmp_path):
    _, ref_db, ref, _ = tiny
    db = tmp_path / "four.db"
    shutil.copy(ref_db, db)
    with MemoryStore.open(db, writer=False) as st:
        before = st.metrics()
    as_schema_4(db)
    assert schema_of(db) == 4
    with MemoryStore.open(db) as st:
        assert st.upgraded_from == 4
        assert st.metrics() == before and len(before) > 100
        assert {n for _, n, _ in st.metrics(prefix="probe:")} >= {"probe:success_rate"}
    conn = sqlite3.connect(db)
    kinds = dict(conn.execute("SELECT name, type FROM sqlite_master WHERE name LIKE 'metric%'"))
    conn.close()
    assert kinds == {"metrics": "view", "metric_values": "table", "metric_names": "table"}
    assert stats_json(db)["digest"] == ref["digest"]
    out = cli("resume", db, "--steps", 2, "--quiet")
    assert out.returncode == 0, out.stderr
    after = stats_json(db)
    assert after["step"] == ref["step"] + 2 and after["schema_version"] == SCHEMA_VERSION
    with MemoryStore.open(db, writer=False) as st:
        steps = [s for s, _, _ in st.metrics("reach_error_cm")]
    assert steps == sorted(steps) and steps[-1] == after["step"] - 1 == ref["step"] + 1
