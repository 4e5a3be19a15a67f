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


"""The benchmarks that need no ROS: the command's report and tables, and the fixed point.

``bench`` runs its ROS-free sections here in a process where rclpy cannot be imported. No
timing is asserted: speed is what ``bench`` measures, never what a test requires.
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pm_joint_ros.benchmarks import compensator
from pm_joint_ros.benchmarks.harness import spread

ASKED = ('offline', 'controller', 'compensator')      # not in the order of the tables
WITHOUT_ROS = "import sys; sys.modules['rclpy'] = None; "   # import rclpy raises ImportError


@pytest.fixture(scope='module')
def quick_bench(tmp_path_factory):
    """``bench --quick`` of the sections ASKED, without rclpy: its run, report and output."""
    out = tmp_path_factory.mktemp('bench')
    args = ['--quick', '--out', str(out), *(a for name in ASKED for a in ('--section', name))]
    done = subprocess.run([sys.executable, '-c', WITHOUT_ROS + 'from pm_joint_ros import bench; '
                           'sys.exit(bench.main(sys.argv[1:]))', *args],
                          capture_output=True, text=True)
    report = json.loads((out / 'bench.json').read_text()) if done.returncode == 0 else None
    return done, report


def test_bench_runs_its_ros_free_sections_where_rclpy_cannot_be_imported(quick_bench):
    done, _ = quick_bench
    assert done.returncode == 0, done.stderr


def test_the_json_holds_every_section_asked_and_no_other(quick_bench):
    _, report = quick_bench
    assert set(report) == {'machine', 'scenario', 'quick', *ASKED}
    assert report['quick'] is True and report['scenario'] == 'case1_deadzone'


def test_the_json_describes_the_machine(quick_bench):
    _, report = quick_bench
    assert {'cpu', 'cores', 'python', 'numpy', 'rclpy', 'platform'} <= set(report['machine'])


def test_the_controller_rows_are_named_for_their_cases(quick_bench):
    _, report = quick_bench
    assert [row['case'] for row in report['controller']] == [
        'adaptive_nn, n = 11, m = 21 (paper)', 'adaptive_nn, n = 50, m = 100', 'pd']


def test_the_offline_rows_are_the_two_control_rates(quick_bench):
    _, report = quick_bench
    assert [row['control_rate'] for row in report['offline']] == [1000.0, 10000.0]


def test_every_figure_is_the_median_of_quick_s_three_repeats_within_their_range(quick_bench):
    _, report = quick_bench
    figures = [row['step_us'] for row in report['controller']] + \
        [row['simulated_s_per_wall_s'] for row in report['offline']] + \
        [report['compensator']['static_us'], report['compensator']['fixed_point_us']]
    for figure in figures:
        assert figure['repeats'] == 3
        assert 0 < figure['min'] <= figure['median'] <= figure['max'], figure


def test_the_fixed_point_converged_at_every_step_of_the_quick_run(quick_bench):
    _, report = quick_bench
    c = report['compensator']
    assert c['steps'] == 2000 and c['weights_after_s'] == 2.0      # 2 s at 1 kHz
    assert c['not_converged'] == 0
    assert 1 <= c['iterations_median'] <= c['iterations_max'] < compensator.MAX_ITERATIONS


def table_titles(output: str) -> list:
    """The first header cell of every Markdown table in ``output``."""
    lines = output.splitlines()
    return [line.split(' | ')[0][2:] for line, below in zip(lines, lines[1:])
            if below.startswith('|---')]


def test_one_table_per_section_asked_in_the_order_of_the_sections(quick_bench):
    done, _ = quick_bench
    assert table_titles(done.stdout) == ['controller step', 'NN2 compensator, per step',
                                         'offline simulation']


def test_a_table_row_is_printed_for_every_row_of_the_report(quick_bench):
    done, report = quick_bench
    lines = done.stdout.splitlines()
    starts = [f"| {row['case']} | " for row in report['controller']] + \
        [f"| {row['control_rate']:g} Hz | " for row in report['offline']] + \
        ['| static (the paper) | ', f'| fixed point to {compensator.TOLERANCE:g} V | ']
    for start in starts:
        assert sum(line.startswith(start) for line in lines) == 1, start


def test_the_output_ends_with_where_the_json_was_written(quick_bench):
    done, _ = quick_bench
    last = done.stdout.splitlines()[-1]
    assert last.startswith('wrote ') and Path(last[len('wrote '):]).name == 'bench.json'


def test_a_spread_is_the_median_of_the_repeats_and_their_range():
    assert spread([3.0, 1.0, 10.0, 2.0]) == {'median': 2.5, 'min': 1.0, 'max': 10.0,
                                             'repeats': 4}


def test_the_recurrent_compensator_is_solved_to_its_fixed_point():
    rng = np.random.default_rng(3)
    w_b, v_b = rng.uniform(-0.3, 0.3, (5, 21)), rng.uniform(-0.3, 0.3, 22)
    y_in = np.array([2.0, -4.0, 0.01, 1.5, 1.0])
    u_dl, iterations, converged = compensator.fixed_point_output(w_b, v_b, y_in, u_dc=2.0,
                                                                 u_dr=-0.5, start=0.0)
    y_in[0] = 2.0 - u_dl - 0.5
    assert converged and iterations > 1
    assert abs(compensator.nn2_output(w_b, v_b, y_in) - u_dl) < 1e-8
