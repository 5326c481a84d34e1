"""See the robot: ``nico-life video`` films real reaches, ``nico-life watch`` follows a real run,
``report`` starts with a still of NICO; bad paths are one line and exit 2."""

import re
import subprocess
import time

import cv2
import numpy as np
import pytest

from conftest import cli, cmd, one_error_line, stats_json
from nico_life.store import MemoryStore

pytestmark = pytest.mark.slow


def frames_of(path):
    cap = cv2.VideoCapture(str(path))
    frames = []
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        frames.append(frame)
    return cap, frames


def test_video_has_the_frames_asked_for_and_moves(tiny, tmp_path):
    _, db, _, _ = tiny
    before = db.read_bytes()
    out = tmp_path / "reach.mp4"
    run = cli("video", db, "--out", out, "--reaches", 2, "--size", "320x240", "--fps", 10,
              "--seconds-per-reach", 3, "--quiet")
    assert run.returncode == 0, run.stderr
    assert f"{out}: 60 frames, 320x240 at 10 fps" in run.stdout
    cap, frames = frames_of(out)
    assert len(frames) == 60 == int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    assert frames[0].shape == (240, 320, 3)
    diffs = [np.abs(a.astype(int) - b).mean() for a, b in zip(frames, frames[1:])]
    # within each reach's clip the arm and head move (after the ball appears, before the outcome):
    # a still frame differs from the one before by the codec's noise (0.01 at most)
    for clip in (diffs[:29], diffs[30:59]):
        assert sum(d > 0.05 for d in clip) >= 8 and max(clip) > 0.5, " ".join(f"{x:.2f}" for x in clip)
    assert db.read_bytes() == before, "the memory is only read"


def test_video_as_gif(tiny, tmp_path):
    from PIL import Image

    _, db, _, _ = tiny
    out = tmp_path / "reach.gif"
    run = cli("video", db, "--out", out, "--reaches", 1, "--size", "160x120", "--fps", 8,
              "--seconds-per-reach", 2, "--quiet")
    assert run.returncode == 0, run.stderr
    with Image.open(out) as gif:
        assert gif.size == (160, 120) and gif.n_frames > 2
        total_ms = 0
        for k in range(gif.n_frames):  # a GIF merges repeated frames into longer ones
            gif.seek(k)
            total_ms += gif.info["duration"]
    assert abs(total_ms - 16 * 125) <= 10 * gif.n_frames, "16 frames of 1/8 s (GIF delays: 10 ms steps)"


def test_video_of_bad_memories_is_one_line(tmp_path):
    empty = tmp_path / "empty.db"
    MemoryStore.create(empty, scenario="name: x\nseed: 0\nsteps: 1\n", seed=0).close()
    for memory, needle in ((tmp_path / "missing.db", "no such memory file"),
                           (empty, "no checkpoint yet")):
        run = cli("video", memory, "--out", tmp_path / "v.mp4")
        assert run.returncode == 2 and needle in one_error_line(run.stderr)
    run = cli("video", empty, "--out", tmp_path / "v.mkv")
    assert run.returncode == 2 and ".mp4" in one_error_line(run.stderr)
    assert not (tmp_path / "v.mp4").exists()


def test_watch_follows_a_running_daemon_until_it_stops(tiny, tmp_path):
    scenario, _, reference, _ = tiny
    db = tmp_path / "live.db"
    run = subprocess.Popen(cmd("run", scenario, "--db", db, "--quiet"), stderr=subprocess.PIPE,
                           text=True)
    while not db.exists() and run.poll() is None:
        time.sleep(0.05)
    # looks 20 times a second: the 16 steps take about a second
    watch = subprocess.Popen(cmd("watch", db, "--every", 0.05), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while time.time() < deadline and run.poll() is None:  # until the bootstrap's checkpoint
        if stats_json(db)["step"] is not None:
            break
        time.sleep(0.2)
    # a video of the memory while it is being written: read only, the daemon goes on
    film = cli("video", db, "--out", tmp_path / "live.mp4", "--reaches", 1, "--size", "160x120",
               "--fps", 5, "--seconds-per-reach", 1, "--quiet")
    assert run.wait(timeout=300) == 0, run.stderr.read()
    out, err = watch.communicate(timeout=300)
    assert film.returncode == 0, film.stderr
    assert watch.returncode == 0, err
    lines = out.strip().splitlines()
    steps = [int(m[1]) for m in (re.search(r"step (\d+)/16", line) for line in lines) if m]
    assert steps == sorted(steps) and len(set(steps)) >= 2, lines
    assert "writer pid" in lines[0] and "no writer" in lines[-1] and steps[-1] == 16
    assert stats_json(db)["digest"] == reference["digest"], "watching and filming change nothing"


def test_watch_of_a_finished_run_shows_it_once(tiny, tmp_path):
    _, db, _, _ = tiny
    out = cli("watch", db)
    assert out.returncode == 0, out.stderr
    (line,) = out.stdout.strip().splitlines()
    assert "step 16/16" in line and "no writer" in line and "success" in line
    bad = cli("watch", tmp_path / "missing.db")
    assert bad.returncode == 2 and "no such memory file" in one_error_line(bad.stderr)
