"""Where the code names a readout, an event kind or a skill, and which functions are long.

Run:  python tools/layer_counts.py [PACKAGE_DIR]    (default: nico_life)

A "place" is a string constant in code (docstrings excluded) equal to a readout's, an event
kind's or a skill's name; each should be named where it is defined and read from there
everywhere else. tests/test_layout.py keeps it so.
"""

from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

NAMES = {
    "readout": ("paper", "local", "stereo"),
    "event kind": ("lock_joint", "unlock_joint", "target_region", "sensor_noise"),
    "skill": ("gaze", "arm", "eye_hand"),
}
LONG_LINES = 50


def _docstrings(tree: ast.AST) -> set[int]:
    out = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) \
                and body and isinstance(body[0], ast.Expr) \
                and isinstance(body[0].value, ast.Constant):
            out.add(id(body[0].value))
    return out


def scan(package: Path) -> tuple[dict[str, list[str]], list[tuple[int, str]]]:
    """({kind: ["file:line 'name'", ...]}, [(lines, "file:line function")] of long functions)."""
    places: dict[str, list[str]] = defaultdict(list)
    long_functions = []
    for path in sorted(package.rglob("*.py")):
        tree = ast.parse(path.read_text())
        rel = path.relative_to(package.parent).as_posix()
        docs = _docstrings(tree)
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > LONG_LINES:
                    long_functions.append((n, f"{rel}:{node.lineno} {node.name}"))
            if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                    and id(node) not in docs:
                for kind, names in NAMES.items():
                    if node.value in names:
                        places[kind].append(f"{rel}:{node.lineno} {node.value!r}")
    return dict(places), sorted(long_functions, reverse=True)


def main() -> None:
    package = Path(sys.argv[1] if len(sys.argv) > 1 else "nico_life")
    places, long_functions = scan(package)
    print(f"functions over {LONG_LINES} lines: {len(long_functions)}")
    for n, where in long_functions:
        print(f"  {n:4d} {where}")
    for kind in NAMES:
        found = places.get(kind, [])
        files = sorted({p.split(":")[0] for p in found})
        print(f"{kind} names: {len(found)} places in {len(files)} files")
        for p in found:
            print(f"  {p}")


if __name__ == "__main__":
    main()
