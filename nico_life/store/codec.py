"""How values become SQLite blobs: float rows as little-endian float64, agent state as tagged
blobs (``A`` + a JSON header + raw array bytes for numpy arrays, ``J`` + JSON for the rest)."""

from __future__ import annotations

import json
import struct
from typing import Any

import numpy as np

__all__ = ["f4", "f4_rows", "f8", "f8_rows", "encode", "decode"]


def f8(a) -> bytes:
    """The bytes of ``a`` as contiguous little-endian float64."""
    return np.ascontiguousarray(a, dtype="<f8").tobytes()


def f4(a) -> bytes:
    """The bytes of ``a`` as contiguous little-endian float32 (for values that are float32)."""
    return np.ascontiguousarray(a, dtype="<f4").tobytes()


def f4_rows(blobs, width: int) -> np.ndarray:
    """Concatenated float32 blobs as an (N, width) float64 array (a fresh copy)."""
    return np.frombuffer(b"".join(blobs), "<f4").reshape(-1, width).astype(np.float64)


def f8_rows(blobs, width: int) -> np.ndarray:
    """Concatenated float64 blobs as an (N, width) array (a fresh copy, writable)."""
    return np.frombuffer(b"".join(blobs), "<f8").reshape(-1, width).copy()


def encode(value: Any) -> bytes:
    if isinstance(value, np.ndarray):
        head = json.dumps({"dtype": value.dtype.str, "shape": list(value.shape)}).encode()
        return b"A" + struct.pack("<I", len(head)) + head + np.ascontiguousarray(value).tobytes()
    return b"J" + json.dumps(value).encode()


def decode(blob: bytes) -> Any:
    if blob[:1] == b"A":
        (n,) = struct.unpack("<I", blob[1:5])
        head = json.loads(blob[5:5 + n])
        return np.frombuffer(blob[5 + n:], dtype=head["dtype"]).reshape(head["shape"]).copy()
    return json.loads(blob[1:])
