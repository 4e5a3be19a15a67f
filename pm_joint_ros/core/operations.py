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

"""The arithmetic the controller's classes are written over: one run, or B runs at once.

The law (control_law.py), the dead-zone inverse (deadzone_inverse.py), the observer and the
estimating wrapper (observer.py) are each written once over an ``ops`` object: ``ONE_RUN``
(floats and the small arrays of one run: what the nodes and ``simulate`` use) or ``Runs(B)``
(the same fields with a leading axis of B runs: what ``batch.simulate_batch`` uses). Arrays are
indexed from their last axis (``x[..., j]``), so one body serves both shapes.

``Runs`` gives every run the bits ``ONE_RUN`` gives it. Elementwise ``+ - * /``, ``sqrt``,
``copysign`` and comparisons are exact on arrays; these are not, and are done as the one run
does them: Python's ``max``/``min`` (which keep the first argument on a tie, so the sign of a
zero). The rest is one function for both, applied to one run or to B along the last axes:
``tanh`` is numpy's (``math.tanh``, libm, differs from numpy's vectorized tanh in the last bit
on about a third of all inputs; numpy gives a number the bits it gives it inside an array of
any length), and the products of vectors and matrices are explicit sums in a fixed order
(``dot``: numpy's ``add.reduce`` of a row, the same for a row of B; ``vector_matrix``,
``matrix_vector``: term after term). BLAS (``np.dot``) would give each run other bits than a
product over B runs, and stacked ``np.matmul`` calls it once per run: about 2 us a run.
"""
from __future__ import annotations

import math
import operator
from typing import Any, Callable, Iterable, List, Optional, Sequence, Tuple, Union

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


def dot_last(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """sum_j a_j b_j over the last axis (numpy's pairwise sum of each row: one run's bits)."""
    return np.add.reduce(a * b, axis=-1)


def dot_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``dot_last`` of each of B rows, its bits; fewer than 8 terms summed down the columns.

    numpy sums fewer than 8 terms as 0.0 + x_1 + x_2 + ... in order (its pairwise sum starts at
    8): down the columns that is a few additions over B instead of a reduction that loops over
    the B rows (3x faster for B = 500 and 4 terms).
    """
    if a.shape[-1] >= 8:
        return dot_last(a, b)
    terms = a * b
    total = 0.0 + terms[..., 0]
    for j in range(1, terms.shape[-1]):
        total += terms[..., j]
    return total


def vector_matrix(x: np.ndarray, a: np.ndarray, out: np.ndarray) -> np.ndarray:
    """x^T a into ``out``: x (..., k), a (..., k, n) (k >= 2); the terms x_j a_j added in order."""
    terms = x[..., :, None] * a
    np.add(terms[..., 0, :], terms[..., 1, :], out=out)
    for j in range(2, x.shape[-1]):
        out += terms[..., j, :]
    return out


def matrix_vector(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """a x: a (..., n, k), x (..., k) (k >= 2); the terms a_j x_j (columns) added in order."""
    terms = a * x[..., None, :]
    out = terms[..., 0] + terms[..., 1]
    for j in range(2, x.shape[-1]):
        out += terms[..., j]
    return out


def tanh(x: float) -> float:
    """numpy's tanh of one number, as a float: the function ``Runs.tanh`` applies per run."""
    return float(np.tanh(x))


def saturation(u: float, low: float, high: float) -> Tuple[float, float]:
    """(clip(u, low, high), sigma): sigma = clipped / u, the anti-windup scale (1 inside)."""
    if u > high:
        return high, high / u
    if u < low:
        return low, low / u
    return u, 1.0


class OneRun:
    """The operations of one run: floats, ``math``, ``np.dot``."""

    sqrt = staticmethod(math.sqrt)
    tanh = staticmethod(tanh)
    copysign = staticmethod(math.copysign)
    isfinite = staticmethod(math.isfinite)
    maximum = staticmethod(max)
    minimum = staticmethod(min)
    saturation = staticmethod(saturation)

    @staticmethod
    def gather(items: Any, value: Callable[[Any], Any]) -> Any:
        """``value`` of the run's item (a gain, a setting)."""
        return value(items)

    # a value of the run, to multiply an array of the run with: the value itself (+x is x)
    per_run = staticmethod(operator.pos)

    @staticmethod
    def array(*shape: int, fill: float = 0.0) -> np.ndarray:
        """An array of the run's shape ``shape``."""
        return np.full(shape, fill)

    @staticmethod
    def zeros() -> float:
        """One number per run, zero."""
        return 0.0

    @staticmethod
    def where(condition: bool, a: Any, b: Any) -> Any:
        """a where the condition holds, else b."""
        return a if condition else b

    where_rows = where
    every = staticmethod(bool)      # whether the condition holds in every run

    @staticmethod
    def dot(a: np.ndarray, b: np.ndarray) -> float:
        """The dot product of two vectors."""
        return float(dot_last(a, b))

    @staticmethod
    def norm(a: np.ndarray) -> float:
        """The Frobenius norm."""
        flat = a.reshape(-1)
        return math.sqrt(float(dot_last(flat, flat)))

    vector_matrix = staticmethod(vector_matrix)     # x^T a, into ``out``
    matrix_vector = staticmethod(matrix_vector)     # a x
    components = staticmethod(np.ndarray.tolist)    # the entries of a vector, to unpack

    @staticmethod
    def each_run(function: Callable[..., Any], *values: Any) -> Any:
        """``function`` of the run's values."""
        return function(*values)


ONE_RUN = OneRun()


class Runs:
    """The operations of B runs over a leading axis, each run's bits those of ``OneRun``."""

    sqrt = staticmethod(np.sqrt)
    tanh = staticmethod(np.tanh)
    copysign = staticmethod(np.copysign)
    isfinite = staticmethod(np.isfinite)
    maximum = staticmethod(py_max)
    minimum = staticmethod(py_min)

    def __init__(self, size: int) -> None:
        self.size = size

    @staticmethod
    def saturation(u: np.ndarray, low: np.ndarray, high: np.ndarray
                   ) -> Tuple[np.ndarray, np.ndarray]:
        """``saturation`` per run; low, high +-inf for a run without a limit."""
        above, below = u > high, u < low
        return (np.where(above, high, np.where(below, low, u)),
                np.where(above, high / u, np.where(below, low / u, 1.0)))

    @staticmethod
    def gather(items: Sequence, value: Callable[[Any], Any]) -> Any:
        """``value`` of each run's item, stacked (a tuple of arrays for a tuple value)."""
        values: List = [value(item) for item in items]
        if isinstance(values[0], tuple):
            parts = [np.stack(part) for part in zip(*values)]
            return type(values[0])(*parts) if hasattr(values[0], '_fields') else tuple(parts)
        return np.stack(values) if isinstance(values[0], np.ndarray) else column(values)

    @staticmethod
    def ranges(ranges: Sequence[Optional[Tuple[float, float]]]
               ) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """(low, high) of each run's range, (-inf, inf) for none; None if no run has one."""
        if all(r is None for r in ranges):
            return None
        full = [r or (-math.inf, math.inf) for r in ranges]
        return column(low for low, _ in full), column(high for _, high in full)

    @staticmethod
    def per_run(x: np.ndarray) -> np.ndarray:
        """One value per run, to multiply arrays of one more axis with."""
        return x[:, None]

    def array(self, *shape: int, fill: float = 0.0) -> np.ndarray:
        return np.full((self.size,) + shape, fill)

    def zeros(self) -> np.ndarray:
        return np.zeros(self.size)

    where = staticmethod(np.where)

    @staticmethod
    def where_rows(condition: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Row a where the run's condition holds, else row b."""
        return np.where(condition[:, None], a, b)

    @staticmethod
    def every(condition: np.ndarray) -> bool:
        return bool(condition.all())

    dot = staticmethod(dot_rows)

    @staticmethod
    def norm(a: np.ndarray) -> np.ndarray:
        flat = a.reshape(len(a), -1)
        return np.sqrt(dot_rows(flat, flat))

    vector_matrix = staticmethod(vector_matrix)
    matrix_vector = staticmethod(matrix_vector)

    @staticmethod
    def components(x: np.ndarray) -> np.ndarray:
        return x.T

    @staticmethod
    def each_run(function: Callable[..., Any], *values: np.ndarray) -> List:
        """``function`` of each run's values: a list of B results."""
        return [function(*row) for row in zip(*values)]


Ops = Union[OneRun, Runs]     # what the controller's classes are written over
