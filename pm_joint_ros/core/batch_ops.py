# Copyright 2026 pm_joint_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The few operations over a leading batch axis that differ from numpy's own to match the scalar.

The scalar step works on Python floats and tiny arrays. Elementwise ``+ - * /``, ``sqrt``,
``copysign`` and comparisons give the same bits on arrays of B runs; these do not, and are
written here once: Python's ``max``/``min`` (which keep the first argument on a tie, so the
sign of a zero), ``math`` functions (numpy's ``sin``, ``cos``, ``tanh`` differ in the last bit
on some inputs) and dot products (``np.dot`` is BLAS; stacked ``np.matmul`` calls the same
routine per run, einsum and explicit sums do not).
"""
from __future__ import annotations

from typing import Callable, Iterable

import numpy as np


def column(values: Iterable[float]) -> np.ndarray:
    """One value per run, as an array of floats."""
    return np.array(list(values), dtype=float)


def py_max(a, b) -> np.ndarray:
    """``max(a, b)`` per run: b only where b > a (a NaN a stays)."""
    return np.where(b > a, b, a)


def py_min(a, b) -> np.ndarray:
    """``min(a, b)`` per run: b only where b < a."""
    return np.where(b < a, b, a)


def each(function: Callable[[float], float], x: np.ndarray) -> np.ndarray:
    """``function`` (of ``math``) per element."""
    return np.fromiter(map(function, x.tolist()), float, x.size)


def dot_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per run the ``np.dot`` of two vectors, (B, k) with (B, k)."""
    return np.matmul(a[:, None, :], b[:, :, None])[:, 0, 0]


def vector_matrix(x: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Per run ``np.dot(x, a)``, (B, k) with (B, k, n): (B, n)."""
    return np.matmul(x[:, None, :], a)[:, 0, :]


def matrix_vector(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Per run ``a @ x``, (B, n, k) with (B, k): (B, n)."""
    return np.matmul(a, x[:, :, None])[:, :, 0]


def saturation(u: np.ndarray, low: np.ndarray, high: np.ndarray):
    """``control_law.saturation`` per run: (clipped, sigma); low, high +-inf for no limit."""
    above, below = u > high, u < low
    return (np.where(above, high, np.where(below, low, u)),
            np.where(above, high / u, np.where(below, low / u, 1.0)))
