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

"""The benchmark command: its fixed-point compensator is solved, its report is complete.

No timing is asserted: speed is what `bench` measures, never what a test requires.
"""
import json

import numpy as np

from pm_joint_ros import bench
from pm_joint_ros.benchmarks import compensator


def test_the_recurrent_compensator_is_solved_to_its_fixed_point():
    rng = np.random.default_rng(3)
    w_b, v_b = rng.uniform(-0.3, 0.3, (5, 21)), rng.uniform(-0.3, 0.3, 22)
    y_in = np.array([2.0, -4.0, 0.01, 1.5, 1.0])
    u_dl, iterations, converged = compensator.fixed_point_output(w_b, v_b, y_in, u_dc=2.0,
                                                                 u_dr=-0.5, start=0.0)
    y_in[0] = 2.0 - u_dl - 0.5
    assert converged and iterations > 1
    assert abs(compensator.nn2_output(w_b, v_b, y_in) - u_dl) < 1e-8


def test_bench_writes_every_section_it_ran_with_the_machine(tmp_path, capsys):
    assert bench.main(['--quick', '--out', str(tmp_path), '--section', 'controller',
                       '--section', 'compensator', '--section', 'offline']) == 0
    report = json.loads((tmp_path / 'bench.json').read_text())
    assert {'cpu', 'cores', 'python', 'numpy', 'rclpy'} <= set(report['machine'])
    assert [row['case'] for row in report['controller']] == [
        'adaptive_nn, n = 11, m = 21 (paper)', 'adaptive_nn, n = 50, m = 100', 'pd']
    assert all(row['step_us']['repeats'] == 3 and row['step_us']['median'] > 0
               for row in report['controller'])
    assert report['compensator']['not_converged'] == 0
    assert [row['control_rate'] for row in report['offline']] == [1000.0, 10000.0]
    assert 'lockstep' not in report and '| pd |' in capsys.readouterr().out
