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

"""A run as it went over the topics, put back together: the same trace and metrics as offline.

The controller stamps each ``reference`` with the stamp of the ``joint_states`` it served, and
publishes one ``voltage_command`` per reference. So the k-th reference and command belong to one
control instant, and the state of that instant is the one with the reference's stamp. In lockstep
the plant applies every command and publishes one ``actuator_output`` for each, so the k-th
output belongs to that instant too, and an instant is complete only with its output (a command
the plant never applied, because the run ended, is no instant); in wall-clock time it applies
only the newest command and outputs may be fewer: the trace then pads ``v`` with NaN, and the
metrics of ``v`` use every output received.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from .metrics import compute_metrics

RUN_TRACE_KEYS = ('t', 'y1', 'y2', 'theta_d', 'dtheta_d', 'e1', 'u', 'v')
# The study's traces of every run: key 'SCENARIO/CONTROLLER/QUANTITY', float32 (enough for figures)
STUDY_TRACES = 'traces.npz'


@dataclass
class RunSamples:
    """Messages of one run, as numbers: append as they arrive, then ask for trace or metrics."""

    states: Dict[int, Tuple[float, float]] = field(default_factory=dict)   # stamp ns -> y
    references: List[Tuple[int, float, float]] = field(default_factory=list)
    commands: List[float] = field(default_factory=list)
    outputs: List[float] = field(default_factory=list)
    controller_state: Dict[str, float] = field(default_factory=dict)     # the latest
    lockstep: bool = False           # simulated time: every command has its output

    def instants(self) -> int:
        """Control instants complete so far: reference, command, state (and output in lockstep)."""
        n = min(len(self.references), len(self.commands))
        if self.lockstep:
            n = min(n, len(self.outputs))
        while n and self.references[n - 1][0] not in self.states:
            n -= 1
        return n

    def keep(self, instants: int) -> None:
        """Drop what came after the first ``instants`` control instants (a run's end)."""
        del self.references[instants:], self.commands[instants:], self.outputs[instants:]

    def trace(self) -> Dict[str, np.ndarray]:
        n = self.instants()
        refs = self.references[:n]
        start = refs[0][0] if refs else 0
        y = np.array([self.states.get(stamp, (np.nan, np.nan)) for stamp, _, _ in refs])
        trace = {'t': np.array([(stamp - start) / 1e9 for stamp, _, _ in refs]),
                 'y1': y[:, 0] if n else np.zeros(0), 'y2': y[:, 1] if n else np.zeros(0),
                 'theta_d': np.array([pos for _, pos, _ in refs]),
                 'dtheta_d': np.array([vel for _, _, vel in refs]),
                 'u': np.array(self.commands[:n]),
                 'v': np.array(self.outputs[:n] + [np.nan] * (n - len(self.outputs[:n])))}
        trace['e1'] = trace['y1'] - trace['theta_d']
        return trace

    def metrics(self, diverged_at: Optional[float] = None) -> Dict[str, object]:
        trace = self.trace()
        norms = {key: self.controller_state.get(key) for key in
                 ('norm_Va', 'norm_Vb', 'norm_Wb', 'zeta')}
        return compute_metrics(trace['t'], trace['e1'], trace['u'], self.outputs, norms,
                               diverged_at)
