"""What every row mapper of the store shares: the connection it reads and writes, and the names
of the objects its table holds."""

from __future__ import annotations

import sqlite3
from typing import ClassVar

__all__ = ["Rows"]


class Rows:
    """A row mapper over one connection; ``table``'s column ``key`` names its objects."""

    table: ClassVar[str]
    key: ClassVar[str]

    def __init__(self, conn: sqlite3.Connection):
        self.conn = conn

    def names(self) -> list[str]:
        return [r[0] for r in self.conn.execute(
            f"SELECT DISTINCT {self.key} FROM {self.table} ORDER BY {self.key}")]
