"""I/O faults lose nothing, and say so: a full disk, a file made read-only, an injected I/O error.

Each runs the tiny scenario from the command line. The daemon keeps learning through failed
checkpoints (one warning each), stops after three in a row with one line and exit 3; the file
then passes an integrity check, holds its last good checkpoint, and ``resume`` reaches the digest
of the run that never failed.
"""

import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import TESTS, cli, cmd, helper_env, one_error_line, stats_json

pytestmark = pytest.mark.slow


def warnings(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if "checkpoint failed" in line and "WARNING" in line]


def check_recovers(db: Path, reference: dict, stderr: str, cause: str) -> None:
    line = one_error_line(stderr)
    assert "3 checkpoints in a row failed" in line and cause in line, line
    assert f"nico-life resume {db}" in line and str(db) in line
    # one warning per failure; the two before the last in a row (a failure followed by a
    # checkpoint that fits again, under a size limit, resets the count)
    failed = warnings(stderr)
    assert len(failed) >= 2 and "failure 1 of 3" in failed[-2] and "failure 2 of 3" in failed[-1], \
        stderr
    conn = sqlite3.connect(db)
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    conn.close()
    kept = stats_json(db)["step"]
    assert kept is not None and kept < 16, "the last good checkpoint is kept"
    assert f"the checkpoint of step {kept}" in line
    resumed = cli("resume", db, "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    final = stats_json(db)
    assert final["step"] == 16 and final["digest"] == reference["digest"]


def test_disk_full(tiny, tmp_path):
    """``ulimit -f``: writes past the size limit fail with EFBIG (Python ignores SIGXFSZ)."""
    scenario, ref_db, reference, _ = tiny
    size_kb = ref_db.stat().st_size // 1024
    # a limit that lets the first checkpoints through and stops three in a row: one just above
    # the checkpoint of step 12 lets only the last two fail (the memory's size varies by a few
    # pages from run to run: wall times are recorded, the log is folded on a timer), so look for
    # one that fails earlier
    for fraction in (0.78, 0.7, 0.62, 0.86):
        db = tmp_path / f"full{fraction}.db"
        argv = " ".join(f"'{a}'" for a in cmd("run", scenario, "--db", db))
        run = subprocess.run(["bash", "-c", f"ulimit -f {int(fraction * size_kb)}; exec {argv}"],
                             capture_output=True, text=True, timeout=600)
        if run.returncode == 3 and stats_json(db)["step"] is not None and \
                "3 checkpoints in a row failed" in run.stderr:
            break
    assert run.returncode == 3, run.stderr
    check_recovers(db, reference, run.stderr, "file-size limit")


@pytest.mark.parametrize("what", ["file", "folder"])
def test_made_read_only_while_running(tiny, tmp_path, what):
    scenario, _, reference, _ = tiny
    folder = tmp_path / "memory"
    folder.mkdir()
    db = folder / "ro.db"
    p = subprocess.Popen(cmd("run", scenario, "--db", db), stderr=subprocess.PIPE, text=True)
    lines = []
    for line in p.stderr:
        lines.append(line)
        if "checkpoint at step 4" in line:
            break
    target = db if what == "file" else folder
    mode = target.stat().st_mode
    target.chmod(mode & ~0o222)
    try:
        rest = p.communicate(timeout=600)[1]
    finally:
        target.chmod(mode)
    assert p.returncode == 3, rest
    stderr = "".join(lines) + rest
    check_recovers(db, reference, stderr, "read-only")


def run_failing(scenario, db, failing: str) -> subprocess.CompletedProcess:
    """``nico-life run`` with an I/O error injected into the checkpoint attempts ``failing``."""
    return subprocess.run([sys.executable, str(TESTS / "fault_cli.py"), "run", scenario, "--db", db],
                          capture_output=True, text=True, timeout=600,
                          env=helper_env(NICO_LIFE_FAIL_CHECKPOINTS=failing))


def test_injected_io_errors(tiny, tmp_path):
    scenario, _, reference, _ = tiny
    db = tmp_path / "io.db"
    run = run_failing(scenario, db, "3,4,5")
    assert run.returncode == 3, run.stderr
    check_recovers(db, reference, run.stderr, "disk I/O error")


def rows(db: Path, query: str) -> list:
    conn = sqlite3.connect(db)
    try:
        return sorted(conn.execute(query).fetchall())
    finally:
        conn.close()


def test_a_checkpoint_after_failed_ones_writes_all_they_would_have(tiny, tmp_path):
    """Checkpoints 2 and 3 (steps 4 and 8) fail; the one at step 12 writes their work too."""
    scenario, ref_db, reference, _ = tiny
    db = tmp_path / "retry.db"
    run = run_failing(scenario, db, "2,3")
    assert run.returncode == 0, run.stderr
    assert len(warnings(run.stderr)) == 2 and "checkpoint at step 12" in run.stderr
    assert stats_json(db)["digest"] == reference["digest"]
    for table in ("experience", "experience_sets", "metrics", "events", "neurons", "edges", "links"):
        assert rows(db, f"SELECT * FROM {table}") == rows(ref_db, f"SELECT * FROM {table}"), table
    steps = [s for (s,) in rows(db, "SELECT step FROM checkpoints")]
    assert steps == [0, 12, 16], "the failed checkpoints left no trace but their data"


def test_resume_of_a_read_only_memory_is_refused_in_one_line(tiny, tmp_path):
    _, ref_db, _, _ = tiny
    db = tmp_path / "copy.db"
    db.write_bytes(ref_db.read_bytes())
    db.chmod(0o444)
    out = cli("resume", db, "--steps", "1")
    assert out.returncode == 2
    assert "read-only" in one_error_line(out.stderr)
    db.chmod(0o644)
    assert stats_json(db)["digest"] == stats_json(ref_db)["digest"]
