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

"""The three-layer sigmoid network of Sec. II-C: Psi(z) = [sigma(z_1) ... sigma(z_n), 1]."""
from __future__ import annotations

from typing import Optional

import numpy as np


def sigmoid(z: np.ndarray, out: Optional[np.ndarray] = None) -> np.ndarray:
    """sigma(z) = 1 / (1 + e^-z), the reading of III-B used everywhere (docs/design.md §4).

    With ``out`` (which may be ``z`` itself) it is computed in place, without temporaries: the
    control step calls it twice per period.
    """
    if out is None:
        return 1.0 / (1.0 + np.exp(-z))
    np.negative(z, out=out)
    np.exp(out, out=out)
    out += 1.0
    return np.reciprocal(out, out=out)
