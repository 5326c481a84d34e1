"""The middle layer stays one: each readout, event kind and skill is named where it is defined
(and read from there everywhere else), no function but the GWR's training loop is over 50 lines,
and imports flow one way."""

import ast
import sys

from conftest import ROOT

sys.path.insert(0, str(ROOT / "tools"))
from layer_counts import scan  # noqa: E402

PACKAGE = ROOT / "nico_life"
# where a name may stand besides its definition, and why
ALLOWED = {
    "readout": {"nico_life/skills/tools/readouts.py",  # the definitions
                "nico_life/cli/sweep_cmd.py", "nico_life/sweep/pool.py",  # Ray's "local" mode
                "nico_life/worlds.py"},  # the paper's world, named "paper" as its readout is
    "event kind": {f"nico_life/events/{k}.py" for k in
                   ("lock_joint", "unlock_joint", "target_region", "sensor_noise")}
    | {"nico_life/body/nico_body.py",  # the body's own methods, named in their errors
       # the body's methods the virtual bus's side channel serves (and its client calls)
       "nico_life/virtual_bus/server.py", "nico_life/physical/truth.py"},
    "skill": {"nico_life/skills/catalog.py",  # the definitions
              "nico_life/store/migrations.py"},  # schema 1's rows, described as they were
}


def test_each_name_is_defined_in_one_place():
    places, _ = scan(PACKAGE)
    for kind, found in places.items():
        stray = [p for p in found if p.split(":")[0] not in ALLOWED[kind]]
        assert not stray, f"{kind} named outside its definition: {stray}"
    definitions = [p for p in places["readout"] if "readouts.py" in p]
    assert len(definitions) == 3, definitions


def test_no_function_over_50_lines_but_the_gwr_training_loop():
    _, long_functions = scan(PACKAGE)
    # kernels/gwr.train is one loop over samples: split into helpers it trained at half the speed
    assert [w.split()[-1] for _, w in long_functions] == ["train"], long_functions


def _runtime_imports(tree):
    """The modules a file imports when it runs (``if TYPE_CHECKING:`` blocks left out)."""
    typing_only = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
                   and getattr(node.test, "id", None) == "TYPE_CHECKING"
                   for n in ast.walk(node)}
    return [n.module for n in ast.walk(tree)
            if isinstance(n, ast.ImportFrom) and n.module and id(n) not in typing_only]


def test_imports_flow_one_way():
    """Lower rooms never import higher ones (cli -> recording -> agent/sweep -> skills/events ->
    maps, body, vision, store -> kernels)."""
    above = {"skills": ("agent", "cli", "sweep", "recording"),
             "events": ("agent", "cli", "sweep", "recording"),
             "store": ("agent", "cli", "sweep", "recording", "skills", "events"),
             "body": ("agent", "cli", "sweep", "recording", "skills", "events", "store"),
             "kernels": ("agent", "cli", "sweep", "recording", "skills", "events", "store", "body"),
             "agent": ("cli", "recording"), "sweep": ("cli", "recording"),
             "recording": ("cli",),
             # the physical NICO's backend runs on the robot's computer: nothing above it, and
             # no simulator (tests/test_protocol.py imports it with MuJoCo blocked)
             "physical": ("agent", "cli", "sweep", "recording", "skills", "events", "store",
                          "body", "virtual_bus"),
             "virtual_bus": ("agent", "cli", "sweep", "recording", "skills", "events", "store")}
    for room, forbidden in above.items():
        for path in (PACKAGE / room).rglob("*.py"):
            for module in _runtime_imports(ast.parse(path.read_text())):
                parts = module.split(".")
                if parts[0] == "nico_life" and len(parts) > 1:
                    assert parts[1] not in forbidden, f"{path}: imports {module}"


def test_a_report_of_a_memory_imports_no_body_skills_or_loop():
    # `nico-life stats` on a running daemon's memory answers without loading MuJoCo or the skills
    import subprocess

    script = ("import sys, nico_life, nico_life.agent.report\n"
              "heavy = [m for m in ('mujoco', 'nico_life.agent.loop', 'nico_life.skills.nico')"
              " if m in sys.modules]\n"
              "assert not heavy, heavy\n"
              "from nico_life.agent import Agent\n"
              "assert Agent.__module__ == 'nico_life.agent.loop'\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
