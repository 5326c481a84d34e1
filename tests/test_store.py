import signal
import sqlite3
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from nico_life.gwr import GWR, GWRParams
from nico_life.hebbian import Association
from nico_life.store import (SCHEMA_VERSION, ExperienceBuffer, ExperienceLayout, MemoryStore,
                             StoreError, digest_of, stats)

from conftest import TESTS, helper_env

WORKER = TESTS / "store_worker.py"


def worker(db, steps, seed=3):
    return subprocess.Popen([sys.executable, str(WORKER), str(db), str(steps), str(seed)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=helper_env())


def build(rng, n=2000):
    a = GWR(3, GWRParams(0.5, 0.7, epochs=2), rng=rng)
    b = GWR(4, GWRParams(0.3, 0.5, epochs=2), rng=rng)
    X = rng.uniform(0, 20, (n, 3))
    Q = np.column_stack([X, X.sum(1)])
    a.fit(X)
    b.fit(Q)
    assoc = Association(a, b)
    assoc.learn(X, Q)
    return a, b, assoc, X, Q


def test_checkpoint_and_restore_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    a, b, assoc, X, Q = build(rng)
    exp = ExperienceBuffer(ExperienceLayout(x=3, q=4), capacity=500, rng=rng)
    exp.add(np.hstack([X, Q]), step=1)
    with MemoryStore.create(tmp_path / "m.db", scenario="name: t", seed=0) as st:
        st.track_map("a", a)
        st.track_map("b", b)
        st.track_association("ab", assoc, sensory="a", motor="b")
        st.track_experience("arm", exp)
        st.record_event(1, "lock_joint", {"joint": "r_shoulder_z", "angle_deg": 0})
        full = st.checkpoint(1, state={"rng": rng.bit_generator.state, "body": np.arange(4.0)})
        a.partial_fit(X[:100])
        b.partial_fit(Q[:100])
        assoc.learn(X[:100], Q[:100])
        st.record_metric(2, "error_cm", 2.5)
        inc = st.checkpoint(2, state={"rng": rng.bit_generator.state})
        assert inc.rows_written < full.rows_written / 5, "an incremental checkpoint writes the change"
    s = stats(tmp_path / "m.db")
    assert s["step"] == 2 and s["schema_version"] == SCHEMA_VERSION
    assert s["maps"]["a"] == {"neurons": a.n_neurons, "edges": len(a.edges),
                              "connected": assoc.connected("sensory")}
    assert s["maps"]["b"]["connected"] == assoc.connected("motor")
    assert s["associations"] == {"ab": {"links": assoc.n_links}}
    assert s["experience"] == {"arm": 500}
    assert s["checkpoints"]["count"] == 2 and s["checkpoints"]["last"]["step"] == 2
    assert s["digest"] == digest_of({"a": a, "b": b}, {"ab": assoc})
    with MemoryStore.open(tmp_path / "m.db", writer=False) as st:
        r = np.random.default_rng(99)
        r.bit_generator.state = st.state()["rng"]
        a2, b2 = st.restore_map("a", rng=r), st.restore_map("b", rng=r)
        assoc2 = st.restore_association("ab")
        exp2 = st.restore_experience("arm", rng=r)
        np.testing.assert_array_equal(st.state()["body"], np.arange(4.0))
        assert st.events() == [(1, "lock_joint", {"joint": "r_shoulder_z", "angle_deg": 0})]
        assert st.metrics("error_cm") == [(2, "error_cm", 2.5)]
    assert digest_of({"a": a2, "b": b2}, {"ab": assoc2}) == s["digest"]
    np.testing.assert_array_equal(exp2.rows, exp.rows)
    assert exp2.seen == exp.seen == 2000
    # continuing from the restored memory is identical to continuing the original
    more = np.random.default_rng(7).uniform(0, 20, (300, 3))
    a.fit(more, epochs=2)
    a2.fit(more, epochs=2)
    assert r.bit_generator.state == rng.bit_generator.state
    assert digest_of({"a": a}, {}) == digest_of({"a": a2}, {})


def test_digest_ignores_row_order(tmp_path):
    rng = np.random.default_rng(1)
    a, b, assoc, _, _ = build(rng, 500)
    d = digest_of({"a": a, "b": b}, {"ab": assoc})
    replica_a = GWR(3, a.params, rng=rng)
    snap = a.snapshot()
    order = np.random.default_rng(2).permutation(len(snap.ids))
    from dataclasses import replace
    replica_a.apply_changes(replace(snap, ids=snap.ids[order], weights=snap.weights[order],
                                    habituation=snap.habituation[order],
                                    edges=snap.edges[::-1], edge_ages=snap.edge_ages[::-1]))
    assert digest_of({"a": replica_a, "b": b}, {"ab": assoc}) == d
    assert digest_of({"a": b, "b": a}, {"ab": assoc}) != d


def test_one_writer_and_no_stale_lock(tmp_path):
    db = tmp_path / "m.db"
    MemoryStore.create(db, scenario="x", seed=0).close()
    with MemoryStore.open(db, writer=True):
        t = time.perf_counter()
        with pytest.raises(StoreError, match="another nico-life process"):
            MemoryStore.open(db, writer=True)
        assert time.perf_counter() - t < 1.0, "refused at once"
        MemoryStore.open(db, writer=False).close()  # readers need no lock
    # a writer that dies without closing leaves no lock behind
    p = subprocess.Popen([sys.executable, "-c", "import sys, time; from nico_life.store import "
                          "MemoryStore; s = MemoryStore.open(sys.argv[1]); print('locked', "
                          "flush=True); time.sleep(60)", str(db)], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "locked"
    with pytest.raises(StoreError):
        MemoryStore.open(db, writer=True)
    p.send_signal(signal.SIGKILL)
    p.wait()
    MemoryStore.open(db, writer=True).close()
    with pytest.raises(StoreError, match="already exists"):
        MemoryStore.create(db, scenario="x", seed=0)


def test_readers_never_block_the_writer_nor_see_half_a_checkpoint(tmp_path):
    db = tmp_path / "m.db"
    rng = np.random.default_rng(3)
    a = GWR(2, GWRParams(0.5, 0.7), rng=rng)
    seen, errors, stop = [], [], threading.Event()

    def read():
        while not stop.is_set():
            try:
                s = stats(db)
                # every checkpoint writes the map and its step together
                seen.append((s["step"], s["maps"]["a"]["neurons"], s["checkpoints"]["count"]))
            except Exception as exc:  # pragma: no cover - reported below
                errors.append(exc)

    with MemoryStore.create(db, scenario="x", seed=0) as st:
        st.track_map("a", a)
        st.checkpoint(0, state={})
        expected = {0: 0}
        th = threading.Thread(target=read)
        th.start()
        durations = []
        for step in range(1, 40):
            a.partial_fit(rng.uniform(0, 30, (50, 2)))
            t = time.perf_counter()
            st.checkpoint(step, state={})
            durations.append(time.perf_counter() - t)
            expected[step] = a.n_neurons
        stop.set()
        th.join()
    assert not errors, errors
    assert len(seen) > 5
    for step, neurons, count in seen:
        assert neurons == expected[step] and count == step + 1
    assert max(durations) < 2.0


@pytest.mark.slow
def test_killed_at_random_moments_resumes_exactly(tmp_path):
    # more steps than the 30-odd killed attempts get through (each is killed within 0.2 s of its
    # first step); the last attempt runs the rest
    steps = 800
    ref = worker(tmp_path / "ref.db", steps)
    out, err = ref.communicate(timeout=300)
    assert ref.returncode == 0, err
    reference = out.strip().splitlines()[-1]
    db = tmp_path / "killed.db"
    rng = np.random.default_rng(2024)
    kills = 0
    for attempt in range(200):
        p = worker(db, steps)
        if kills < 32:
            if attempt % 6 == 0:  # now and then while it starts up, creates or restores
                time.sleep(rng.uniform(0.2, 1.0))
            else:  # otherwise once it is training: often inside a checkpoint's transaction
                p.stdout.readline()
                time.sleep(rng.uniform(0.0, 0.2))
            if p.poll() is None:
                p.send_signal(signal.SIGKILL)
                kills += 1
        out, err = p.communicate(timeout=300)
        if db.exists():
            conn = sqlite3.connect(db)
            assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
            conn.close()
            s = stats(db)
            assert s["step"] is None or 0 <= s["step"] <= steps
        if p.returncode == 0:
            break
    assert kills >= 30, f"only {kills} kills happened"
    assert out.strip().splitlines()[-1] == reference
    assert stats(db)["digest"] == stats(tmp_path / "ref.db")["digest"]
    assert stats(db)["step"] == steps


@pytest.mark.parametrize("make,match", [
    (lambda p: p.write_text("hello, not a database " * 20), "not an SQLite database"),
    (lambda p: p.write_bytes(b""), "not an SQLite database"),
    (lambda p: None, "no such memory file"),
])
def test_bad_files_give_one_line_errors(tmp_path, make, match):
    p = tmp_path / "bad.db"
    make(p)
    before = p.read_bytes() if p.exists() else None
    for call in (lambda: MemoryStore.open(p), lambda: stats(p)):
        with pytest.raises(StoreError, match=match) as exc:
            call()
        assert str(p) in str(exc.value) and "\n" not in str(exc.value)
    assert (p.read_bytes() if p.exists() else None) == before


def make_memory(path):
    rng = np.random.default_rng(5)
    a, b, assoc, _, _ = build(rng, 800)
    with MemoryStore.create(path, scenario="x", seed=0) as st:
        st.track_map("a", a)
        st.track_map("b", b)
        st.track_association("ab", assoc, sensory="a", motor="b")
        st.checkpoint(1, state={})


def test_truncated_corrupted_and_newer_files(tmp_path):
    good = tmp_path / "good.db"
    make_memory(good)
    data = good.read_bytes()
    truncated = tmp_path / "truncated.db"
    truncated.write_bytes(data[: len(data) // 3])
    corrupted = tmp_path / "corrupted.db"
    corrupted.write_bytes(data[:4096] + bytes(len(data) - 8192) + data[-4096:])
    newer = tmp_path / "newer.db"
    newer.write_bytes(data)
    conn = sqlite3.connect(newer)
    conn.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'", (str(SCHEMA_VERSION + 1),))
    conn.commit()
    conn.close()
    for path, match in ((truncated, "corrupted|not a readable"), (corrupted, "corrupted|not a readable"),
                        (newer, "newer nico-life")):
        before = path.read_bytes()
        with pytest.raises(StoreError, match=match) as exc:
            MemoryStore.open(path)
        assert str(path) in str(exc.value) and "\n" not in str(exc.value)
        with pytest.raises(StoreError, match=match):
            stats(path)
        assert path.read_bytes() == before, "the file is left untouched"


def test_old_metrics_are_thinned_so_the_file_stays_bounded(tmp_path, monkeypatch):
    from nico_life.store.history import OLD_FACTOR

    monkeypatch.setattr("nico_life.store.history.KEEP_STEPS", 50)
    with MemoryStore.create(tmp_path / "m.db", scenario="x", seed=0) as st:
        for step in range(1, 1201):
            st.record_metric(step, "reach_error_cm", float(step))
            if step % 10 == 0:
                st.checkpoint(step, state={})
        steps = np.array([s for s, _, _ in st.metrics("reach_error_cm")])
    recent = steps[steps >= 1200 - 50]
    assert len(recent) >= 50, "the last KEEP_STEPS steps keep every row"
    assert np.all(steps[steps < 1200 - 60] % 10 == 0), "older steps keep one in 10"
    old = steps[steps < 1200 - OLD_FACTOR * 50 - 10]
    assert old.size and np.all(old % 100 == 0), "much older ones one in 100"
    # thinned in batches of KEEP_STEPS // 5 steps: at most that much more than the rule keeps
    assert len(steps) <= 50 + (OLD_FACTOR - 1) * 50 // 10 + 1200 // 100 + 2 * 10, len(steps)


def test_the_file_breakdown_accounts_for_every_page(tmp_path):
    from nico_life.store import file_breakdown

    with MemoryStore.create(tmp_path / "m.db", scenario="x", seed=0) as st:
        for step in range(1, 2001):
            st.record_metric(step, "reach_error_cm", float(step))
        st.checkpoint(2000, state={})
        st.compact_wal()
        sizes = file_breakdown(tmp_path / "m.db")
    if sizes is None:
        pytest.skip("this SQLite has no dbstat table")
    assert {"metrics", "links", "neurons", "experience", "free"} <= set(sizes)
    assert sizes["metrics"] == max(v for k, v in sizes.items() if k != "free"), "the biggest"
    # every page is in a table (with its indexes) or free: together they are the file
    assert sum(sizes.values()) == pytest.approx((tmp_path / "m.db").stat().st_size / 1e6)


def test_probes_are_never_thinned(tmp_path, monkeypatch):
    monkeypatch.setattr("nico_life.store.history.KEEP_STEPS", 50)
    with MemoryStore.create(tmp_path / "m.db", scenario="x", seed=0) as st:
        for step in range(1, 1201):
            st.record_metric(step, "reach_error_cm", 1.0)
            if step % 7 == 0:
                st.record_metric(step, "probe:success_rate", 0.5)
            if step % 10 == 0:
                st.checkpoint(step, state={})
        probes = [s for s, _, _ in st.metrics(prefix="probe:")]
        assert probes == list(range(7, 1201, 7))
        assert {n for _, n, _ in st.metrics(prefix="reach")} == {"reach_error_cm"}


def test_a_newer_look_supersedes_the_older_one_nearby():
    layout = ExperienceLayout(head_deg=2, hand_cm=1)
    buf = ExperienceBuffer(layout, rng=np.random.default_rng(0), supersede=("head_deg", 0.5))
    buf.add(layout.join(head_deg=[[0, 0], [2, 0]], hand_cm=[[1], [2]]), step=1)
    buf.add(layout.join(head_deg=[[0.3, 0.3]], hand_cm=[[9]]), step=2)  # within 0.5 of the first
    buf.add(layout.join(head_deg=[[2.6, 0]], hand_cm=[[7]]), step=2)  # 0.6 from the second: new
    assert len(buf) == 3 and buf.seen == 4
    assert buf.field("hand_cm")[:, 0].tolist() == [9, 2, 7]
    changes = buf.drain_changes()
    assert sorted(changes.slots.tolist()) == [0, 1, 2] and set(changes.steps.tolist()) == {1, 2}
    with pytest.raises(ValueError, match="supersede"):
        ExperienceBuffer(layout, rng=np.random.default_rng(0), supersede=("hand_deg", 0.5))

