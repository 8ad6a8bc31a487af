"""In-process memo keyed by array contents: per-mesh tables the FE path reuses when a mesh is morphed.

A morphed mesh keeps its triangles and DOF map while its nodes move, so what
depends on the topology alone (the CSR pattern of the assembled matrices) or
can be checked cheaply on the new nodes (the triangle holding each point) is
kept from one solve to the next.  Entries are keyed by a digest of the arrays
they depend on, least recently used dropped beyond the size; thread-safe (the
in-process Dask worker runs tasks in threads).
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from typing import Any

import numpy as np


class ArrayMemo:
    """A bounded least-recently-used map from array contents to values."""

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self._items: "OrderedDict[bytes, Any]" = OrderedDict()
        self._lock = threading.Lock()

    @staticmethod
    def key(*arrays: np.ndarray) -> bytes:
        """Digest of the arrays' shapes, dtypes and bytes."""
        h = hashlib.blake2b(digest_size=16)
        for a in arrays:
            a = np.ascontiguousarray(a)
            h.update(str((a.shape, a.dtype.str)).encode())
            h.update(a.data)
        return h.digest()

    def get(self, key: bytes) -> Any:
        with self._lock:
            value = self._items.get(key)
            if value is not None:
                self._items.move_to_end(key)
            return value

    def put(self, key: bytes, value: Any) -> None:
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.size:
                self._items.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._items.clear()

    def __len__(self) -> int:
        return len(self._items)
