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


"""The benchmarks that need ROS: the recorder's floor process, the lockstep table.

No timing is asserted: speed is what ``bench`` measures, never what a test requires.
"""
import pytest

from pm_joint_ros.benchmarks import lockstep, recorder
from pm_joint_ros.ros.recorder import RECORDED_TYPES


@pytest.mark.parametrize('kind', ['floor', recorder.ONE_TAKE])
def test_the_recorder_floor_process_counts_every_message_offered(kind, domain_id, tmp_path,
                                                                 monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain_id))
    result = recorder.recorder_run(kind, per_topic=50, rate=0.0, busy=0, folder=tmp_path)
    assert result['offered'] == 50 * len(RECORDED_TYPES)
    assert result['kept'] == result['offered']


def test_a_lockstep_case_that_failed_is_a_row_with_its_error_and_every_column():
    row = {'case': 'nodes, one process, SingleThreadedExecutor', 'real_time_factor':
           {'median': 2.0, 'min': 1.5, 'max': 2.5, 'repeats': 3}, 'step_us': 500.0,
           'callbacks_per_step': 3.0, 'floor_round_trip_us': 250.0, 'controller_us': 20.0,
           'plant_us': 3.0, 'rest_us': 477.0}
    failed = {'case': 'nodes, one process, EventsExecutor (spin_once)',
              'error': 'RuntimeError: no spin'}
    header, rule, measured, error, end = lockstep.table([row, failed])
    columns = header.count('|')
    assert rule.count('|') == measured.count('|') == error.count('|') == columns
    assert measured.startswith(f"| {row['case']} | 2 (1.5-2.5) | 500 | 3.00 | 250 | 2.00 |")
    assert error.startswith(f"| {failed['case']} | RuntimeError: no spin |")
    assert end == ''
