"""``nico-life`` with an I/O error injected into chosen checkpoints, for the fault tests.

    NICO_LIFE_FAIL_CHECKPOINTS=3,4,5 python fault_cli.py run SCENARIO --db FILE

The listed checkpoint attempts (1 = the first the process tries) fail inside their transaction,
after the maps, links and experience rows were written, as a failing disk would make them fail.
"""

import os
import sqlite3
import sys

from nico_life.cli import main
from nico_life.store import history

FAIL = {int(n) for n in os.environ.get("NICO_LIFE_FAIL_CHECKPOINTS", "").split(",") if n}
_write = history.History.write
attempts = [0]


def failing_write(self, *args, **kw):
    attempts[0] += 1
    if attempts[0] in FAIL:
        raise sqlite3.OperationalError("disk I/O error")
    return _write(self, *args, **kw)


history.History.write = failing_write

if __name__ == "__main__":
    sys.argv[0] = "nico-life"
    main()
