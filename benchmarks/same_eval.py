"""Whether two ``nico-life eval --json`` results agree, but for the wall-clock seconds: the check
that a change keeps the paper's world bit for bit.

    python benchmarks/same_eval.py BEFORE.json AFTER.json

Prints ``same`` (exit 0), or ``different`` and the first paths that differ (exit 1).
"""

from __future__ import annotations

import json
import sys


def _differences(a, b, path: str = "") -> list[str]:
    """The paths at which ``a`` and ``b`` differ, ignoring every ``seconds`` key."""
    if isinstance(a, dict) and isinstance(b, dict):
        keys = (set(a) | set(b)) - {"seconds"}
        return [d for k in sorted(keys) for d in _differences(a.get(k), b.get(k), f"{path}/{k}")]
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in _differences(x, y, f"{path}[{i}]")]
    return [] if a == b else [path or "/"]


def main() -> None:
    before, after = (json.load(open(p)) for p in sys.argv[1:3])
    found = _differences(before, after)
    print("same" if not found else "different: " + ", ".join(found[:10]))
    sys.exit(1 if found else 0)


if __name__ == "__main__":
    main()
