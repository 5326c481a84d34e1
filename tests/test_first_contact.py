"""What a new user meets first: stats that fit a terminal, the README's figures, the doctor, and a
clear error when mujoco was imported before nico_life."""

import os
import subprocess
import sys

from conftest import ROOT, cli, one_error_line

from nico_life.scenario import Event


def test_event_labels_are_short():
    assert Event(3, "lock_joint", {"joint": "r_shoulder_z", "angle_deg": 0.0}).label() == \
        "lock r_shoulder_z at 0°"
    assert Event(3, "unlock_joint", {"joint": "r_elbow_y"}).label() == "unlock r_elbow_y"
    assert Event(3, "sensor_noise", {"pixels": 0.5}).label() == "eye noise 0.5 px"
    assert Event(3, "target_region", {"center_cm": [35.0, -15.0, 80.0], "radius_cm": 8.0}) \
        .label() == "targets within 8 cm of (35, -15, 80)"


def test_stats_fit_100_columns(tiny):
    _, db, _, _ = tiny
    wide = cli("stats", db, env=dict(os.environ, COLUMNS="200"))
    assert wide.returncode == 0, wide.stderr
    lines = wide.stdout.splitlines()
    assert max(len(line) for line in lines) <= 100, "\n".join(l for l in lines if len(l) > 100)
    label_rows = [line for line in lines if "lock r_shoulder_z at 0°" in line]
    assert len(label_rows) == 3, "the label whole, on one line, in each adaptation table"
    assert "None" not in wide.stdout, "a missing value is a dash"


def test_readme_figures_quick(tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "readme_figures.py"),
                          "--quick", "--out", str(tmp_path)], capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stderr
    table = (tmp_path / "results.md").read_text()
    for row in ("gaze median", "eye-hand success (3 cm)", "locked shoulder, adapted",
                "lock r_shoulder_z at 0°: plateau"):
        assert row in table
    assert "| `paper` | `local` | `stereo` | `maps` |" in table
    for name in ("probe.png", "scene.png"):
        png = (tmp_path / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and 5_000 < len(png) < 300_000


def test_mujoco_imported_first_gives_one_line(tmp_path):
    script = ("import mujoco\nimport nico_life\nfrom nico_life.body import NicoBody\n"
              "NicoBody().render_eye(width=80, height=60)\n")
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    env["DISPLAY"] = ""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env,
                         timeout=120)
    assert run.returncode != 0
    last = run.stderr.strip().splitlines()[-1]
    assert last.startswith("nico_life.body.nico_body.RenderingUnavailable: ")
    assert "set MUJOCO_GL=egl before importing mujoco, or import nico_life first" in last


def test_doctor_passes_here():
    run = cli("doctor")
    assert run.returncode == 0, run.stdout + run.stderr
    lines = run.stdout.splitlines()
    for name in ("python", "mujoco", "dm-control", "numba", "numpy", "opencv-python-headless",
                 "rendering backend", "render right eye", "render left eye", "numba cache",
                 "cores", "numerics"):
        assert any(line.split("  ")[1:2] and line[6:].startswith(name) for line in lines), name
    assert all(line.startswith(("ok  ", "      fix:", "every check")) for line in lines)
    assert "ball at" in run.stdout


def test_doctor_reports_a_backend_that_does_not_exist():
    run = cli("doctor", env=dict(os.environ, MUJOCO_GL="nosuchbackend"))
    assert run.returncode == 1
    failed = [line for line in run.stdout.splitlines() if line.startswith("FAIL")]
    assert failed and "rendering backend" in failed[0] and "nosuchbackend" in failed[0]
    assert "fix: set MUJOCO_GL to one of egl" in run.stdout
    assert "Traceback" not in run.stdout + run.stderr


def test_a_bad_backend_stops_a_run_before_its_memory(tmp_path):
    run = cli("run", ROOT / "scenarios" / "quickstart.yaml", "--db", tmp_path / "m.db",
              env=dict(os.environ, MUJOCO_GL="nosuchbackend"))
    assert run.returncode == 2
    assert "MUJOCO_GL" in one_error_line(run.stderr)
    assert not (tmp_path / "m.db").exists()
