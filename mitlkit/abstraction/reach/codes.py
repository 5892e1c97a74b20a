"""Joint states of T_p as int64 codes Σ_j l_j · cells^j (when cells^N < 2^62), and set operations on sorted codes."""
from __future__ import annotations

import numpy as np

__all__ = ["encode", "decode", "union_sorted", "unique_ints", "merge"]


def union_sorted(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The sorted distinct values of two sorted int64 arrays (a stable sort merges the two runs in linear time)."""
    s = np.sort(np.concatenate([a, b]), kind="stable")
    if len(s) == 0:
        return s
    keep = np.empty(len(s), dtype=bool)
    keep[0] = True
    np.not_equal(s[1:], s[:-1], out=keep[1:])
    return s[keep]


def merge(parts: list[np.ndarray], use_code: bool) -> np.ndarray:
    """The sorted distinct codes (or rows, without codes) of all the parts."""
    return unique_ints(np.concatenate(parts)) if use_code else np.unique(np.concatenate(parts), axis=0)


def encode(rows: np.ndarray, base: int) -> np.ndarray:
    """The code Σ_j rows[:, j] · base^j of each row."""
    code = np.zeros(len(rows), dtype=np.int64)
    for j in range(rows.shape[1] - 1, -1, -1):
        code = code * base + rows[:, j]
    return code


def decode(codes: np.ndarray, base: int, n: int) -> np.ndarray:
    """The rows (n digits in `base`) of the codes: the inverse of `encode`."""
    out = np.empty((len(codes), n), dtype=np.int64)
    rest = codes.copy()
    for j in range(n):
        out[:, j] = rest % base
        rest //= base
    return out


def unique_ints(a: np.ndarray) -> np.ndarray:
    """Sorted distinct values of an int64 array (sort-based: faster here than np.unique's hashing)."""
    if len(a) == 0:
        return a
    s = np.sort(a)
    keep = np.empty(len(s), dtype=bool)
    keep[0] = True
    np.not_equal(s[1:], s[:-1], out=keep[1:])
    return s[keep]
