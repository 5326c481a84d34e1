"""Rerun recordings (the [rerun] extra): a memory's recording and a run's live stream, read back
with Rerun's own dataframe API (rerun.chunk's store and its DataFusion reader)."""

import os
import signal
import socket
import subprocess
import sys
import time
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import rerun as rr  # the [test] extra brings the [rerun] one

from conftest import TINY, cli, one_error_line, run_in, stats_json

SNAPSHOTTED = TINY.replace("checkpoint_every: 4\n", "checkpoint_every: 4\n"
                           "snapshots: {every: 4, keep: 10}\n")
NICO_BODIES = {"torso", "neck", "head", "r_shoulder", "r_collarbone", "r_upper_arm",
               "r_lower_arm", "r_wrist", "r_palm"}


class Recording:
    """An .rrd read back: its entities and, per entity, the ``step`` (and ``reach_s``) values at
    which it has data."""

    def __init__(self, path):
        with warnings.catch_warnings():  # a server's file has no footer: read whole
            warnings.simplefilter("ignore")
            self.store = rr.chunk.RrdReader(path).stream().collect()
        self.entities = {c.entity_path for c in self.store.schema().component_columns()}

    def steps(self, entity: str, column: str, *, index: str = "step") -> list:
        table = self.store.reader(index=index, contents=entity).to_arrow_table()
        name = f"{entity}:{column}"
        rows = [(i, v) for i, v in zip(table.column(index).to_pylist(),
                                       table.column(name).to_pylist()) if v is not None]
        return [i for i, _ in rows]

    def column(self, entity: str, column: str, *, index: str = "step") -> list:
        table = self.store.reader(index=index, contents=entity).to_arrow_table()
        return [v for v in table.column(f"{entity}:{column}").to_pylist() if v is not None]


@pytest.fixture(scope="module")
def snapshotted(tmp_path_factory):
    """The tiny run with a snapshot at every checkpoint."""
    return run_in(tmp_path_factory.mktemp("snapshotted"), SNAPSHOTTED, name="tiny.yaml", db="m.db")


def test_a_memory_recording_holds_the_body_eyes_maps_curves_and_events(snapshotted, tmp_path):
    _, db, stats, _ = snapshotted
    out = tmp_path / "life.rrd"
    run = cli("rerun", db, "--out", out, "--reaches", "3", "--quiet")
    assert run.returncode == 0, run.stderr
    assert "the maps at steps 4, 8, 12, 16, 3 reaches" in run.stdout, run.stdout
    rec = Recording(out)
    bodies = {e.split("/")[3] for e in rec.entities if e.startswith("/world/nico/")}
    assert bodies == NICO_BODIES
    for entity in ("/world/ball", "/world/scene/table", "/world/eyes/right/image",
                   "/world/eyes/left/image", "/world/eyes/right/ball", "/world/reaches/targets",
                   "/world/reaches/hands", "/world/reaches/misses", "/world/maps/arm_sensory",
                   "/world/maps/arm_sensory/edges", "/maps/gaze_sensory", "/maps/gaze_motor",
                   "/maps/eye_hand_head", "/events", "/metrics/probe/success_rate",
                   "/metrics/reach_error_cm", "/metrics/neurons/arm_sensory"):
        assert entity in rec.entities, entity
    # the maps grow on the timeline: at every snapshot and the last checkpoint, as many neurons
    # as the memory's metrics say it had then
    assert rec.steps("/maps/gaze_sensory", "Points2D:positions") == [4, 8, 12, 16]
    sizes = [len(p) for p in rec.column("/world/maps/arm_sensory", "Points3D:positions")]
    neurons = {s: v for s, n, v in _metrics(db) if n == "neurons:arm_sensory"}
    assert sizes == [neurons[s] for s in (4, 8, 12, 16)]
    assert sizes[-1] == stats["maps"]["arm_sensory"]["neurons"]
    # the curves on the steps they were measured at; the lock at its step
    assert rec.steps("/metrics/probe/success_rate", "Scalars:scalars") == [0, 4, 8, 12, 16]
    errors = rec.column("/metrics/reach_error_cm", "Scalars:scalars")
    assert len(errors) == 16 and all(len(e) == 3 for e in errors), "a step's reaches, one row"
    assert rec.steps("/events", "TextLog:text") == [8]
    assert rec.column("/events", "TextLog:text") == \
        [["step 8: lock_joint(angle_deg=0.0, joint=r_shoulder_z)"]]
    # the replica's reaches: frames along reach_s, the eye's image and the arm posed in each
    frames = rec.steps("/world/eyes/right/image", "Image:buffer", index="reach_s")
    poses = rec.steps("/world/nico/r_palm", "Transform3D:translation", index="reach_s")
    assert len(frames) >= 3 * 4 and len(poses) == len(frames)
    palm = np.array(rec.column("/world/nico/r_palm", "Transform3D:translation", index="reach_s"))
    assert np.ptp(palm, axis=0).max() > 0.05, "the arm moves during the reaches (metres)"
    hands = rec.column("/world/reaches/hands", "Points3D:positions", index="reach_s")
    assert [len(h) for h in hands] == [1, 2, 3]


def _metrics(db):
    from nico_life.store import MemoryStore

    with MemoryStore.open(db, writer=False) as store:
        return store.metrics()


def test_a_live_stream_to_a_file_keeps_the_memory_and_holds_every_step(tiny, tmp_path):
    _, _, ref, _ = tiny
    (tmp_path / "tiny.yaml").write_text(TINY)
    out, db = tmp_path / "live.rrd", tmp_path / "live.db"
    run = cli("run", tmp_path / "tiny.yaml", "--db", db, "--rerun-to", out, "--quiet")
    assert run.returncode == 0, run.stderr
    assert stats_json(db)["digest"] == ref["digest"], "streaming changes nothing the agent learns"
    rec = Recording(out)
    assert rec.steps("/world/nico/r_palm", "Transform3D:translation") == list(range(16))
    assert rec.steps("/world/eyes/right/image", "Image:buffer") == list(range(16))
    # the maps at every checkpoint (the bootstrap's at step 0), the curves and the event
    assert rec.steps("/maps/gaze_sensory", "Points2D:positions") == [0, 4, 8, 12, 16]
    assert rec.steps("/metrics/probe/success_rate", "Scalars:scalars") == [0, 4, 8, 12, 16]
    assert rec.steps("/events", "TextLog:text") == [8]
    # resumed and streamed on to a viewer at an address (Rerun's own server, saving what it
    # gets): the maps as they were at the start, then at each checkpoint
    out2 = tmp_path / "more.rrd"
    with rerun_server(out2) as address:
        more = cli("resume", db, "--steps", "4", "--rerun-to", address, "--quiet")
        assert more.returncode == 0, more.stderr
    assert Recording(out2).steps("/maps/gaze_sensory", "Points2D:positions") == [16, 20]


@contextmanager
def rerun_server(save_to):
    """rerun-sdk's own server at a free local port, saving what it is sent into ``save_to``
    (stopped on the way out, once the file has stopped growing): yields its HOST:PORT."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    log = Path(str(save_to) + ".log")
    # `rerun` is rerun-sdk's Python launcher of its binary, a child of its own: the two in a
    # process group of their own, stopped together (a SIGTERM to the launcher alone left the
    # server running after the suite)
    with open(log, "w") as err:
        server = subprocess.Popen([str(Path(sys.executable).parent / "rerun"), "--port", str(port),
                                   "--save", str(save_to)], stdout=err, stderr=err,
                                  start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while "Listening for gRPC connections" not in log.read_text():
            assert server.poll() is None and time.monotonic() < deadline, log.read_text()
            time.sleep(0.1)
        yield f"127.0.0.1:{port}"
    finally:
        try:
            _settled(Path(save_to))
        finally:
            _stop_group(server)


def _stop_group(proc: subprocess.Popen, *, within_s: float = 10.0) -> None:
    """SIGTERM to ``proc``'s process group (the server writes what it gets as it gets it;
    SIGINT's shutdown can hang), then SIGKILL to whatever of it is left after ``within_s``."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        deadline = time.monotonic() + within_s
        while time.monotonic() < deadline:
            proc.poll()  # reap the launcher: a zombie still counts as one of the group
            os.killpg(proc.pid, 0)  # ProcessLookupError once every process of it has ended
            time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait(timeout=10)


def _settled(path: Path, *, quiet_s: float = 0.5, within_s: float = 30.0) -> None:
    """Wait until ``path`` has stopped growing for ``quiet_s``."""
    deadline, size, since = time.monotonic() + within_s, -1, time.monotonic()
    while time.monotonic() < deadline:
        now = path.stat().st_size if path.exists() else -1
        if now != size:
            size, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet_s:
            return
        time.sleep(0.1)


def test_the_store_and_a_live_map_view_agree(snapshotted):
    """The links each neuron carries, counted by SQL in the file and from the agent's own maps."""
    from nico_life.agent.replica import replica
    from nico_life.map_view import MapView
    from nico_life.store import MemoryStore

    _, db, _, _ = snapshotted
    with MemoryStore.open(db, writer=False) as store, replica(db) as agent:
        assocs = [link.assoc for link in agent.skills.links()]
        for name, gwr in agent.skills.maps().items():
            live, stored = MapView.of(name, gwr, assocs), store.map_view(name)
            assert np.array_equal(live.ids, stored.ids) and np.array_equal(live.links, stored.links)
            assert np.array_equal(live.weights, stored.weights)
            assert np.array_equal(np.sort(live.edges, axis=0), np.sort(stored.edges, axis=0))
        assert store.map_view("arm_sensory").links.sum() > 0


def test_rerun_without_the_extra_is_one_line_and_makes_no_memory(tmp_path):
    blocked = tmp_path / "blocked" / "rerun"
    blocked.mkdir(parents=True)
    (blocked / "__init__.py").write_text("raise ImportError('rerun-sdk is not installed')\n")
    (tmp_path / "tiny.yaml").write_text(TINY)
    import os

    env = dict(os.environ, PYTHONPATH=str(tmp_path / "blocked"))
    run = cli("run", tmp_path / "tiny.yaml", "--db", tmp_path / "m.db", "--rerun", env=env)
    assert run.returncode == 2
    line = one_error_line(run.stderr)
    assert "pip install 'nico-life[rerun]'" in line, line
    assert not (tmp_path / "m.db").exists()
    rec = cli("rerun", tmp_path / "m.db", env=env)
    assert rec.returncode == 2 and "no such memory" in one_error_line(rec.stderr)


def test_bad_recording_options_are_one_line(snapshotted, tmp_path):
    _, db, _, _ = snapshotted
    for args, says in ((["--colour", "red"], "--colour"), (["--out", tmp_path / "x.mp4"], "--out"),
                       (["--to", "127.0.0.1:1", "--spawn"], "choose one")):
        run = cli("rerun", db, *args)
        assert run.returncode == 2 and says in one_error_line(run.stderr), run.stderr


def test_the_same_from_python(snapshotted, tmp_path):
    import shutil

    import nico_life

    _, db, _, _ = snapshotted
    result = nico_life.open(db).rerun(tmp_path / "py.rrd", reaches=1)
    assert result.map_steps == (4, 8, 12, 16) and len(result.reach_errors_cm) == 1
    assert "/world/reaches/hands" in Recording(tmp_path / "py.rrd").entities
    copy = tmp_path / "copy.db"
    shutil.copy(db, copy)
    nico_life.resume(copy, steps=2, rerun_to=str(tmp_path / "more.rrd"))
    more = Recording(tmp_path / "more.rrd")
    assert more.steps("/world/nico/r_palm", "Transform3D:translation") == [16, 17]


def test_a_recording_to_a_viewer_at_an_address_coloured_by_links(snapshotted, tmp_path):
    """`nico-life rerun --to HOST:PORT --colour links`: the recording goes to the viewer, and the
    neurons' colours follow the links they carry (none on the unlinked, the most: yellow)."""
    _, db, _, _ = snapshotted
    saved = tmp_path / "viewer.rrd"
    with rerun_server(saved) as address:
        run = cli("rerun", db, "--to", address, "--colour", "links", "--reaches", "0", "--quiet")
        assert run.returncode == 0, run.stderr
        assert "recorded into the viewer" in run.stdout, run.stdout
    rec = Recording(saved)
    colours = np.array(rec.column("/world/maps/arm_sensory", "Points3D:colors")[-1], np.uint32)
    links = np.array(rec.column("/world/maps/arm_sensory", "links")[-1])
    from nico_life.recording.maps import viridis

    expected = viridis(np.log1p(links) / np.log1p(links.max()))
    packed = (expected[:, 0].astype(np.uint32) << 24) | (expected[:, 1].astype(np.uint32) << 16) \
        | (expected[:, 2].astype(np.uint32) << 8) | 0xFF
    assert links.max() > 0 and np.array_equal(colours, packed)
