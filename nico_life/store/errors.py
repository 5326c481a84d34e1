"""The store's errors: each message is one line that names the file and says how to fix it."""

from __future__ import annotations

__all__ = ["StoreError", "CheckpointError"]


class StoreError(Exception):
    """A memory file that cannot be used; the message names the file and says what to do."""


class CheckpointError(StoreError):
    """A checkpoint could not be written; the file still holds the last good one.

    Attributes:
        path: the memory file.
        cause: what went wrong, in a few words (e.g. "no space left on the device").
        fix: what the user should do (e.g. "free some and run `nico-life resume FILE`").
    """

    def __init__(self, path, cause: str, fix: str):
        super().__init__(f"{path}: checkpoint failed: {cause}; {fix}")
        self.path = path
        self.cause = cause
        self.fix = fix
