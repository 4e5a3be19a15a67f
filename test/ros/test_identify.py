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

"""identify on recordings of ``sil --record``: the scenario file, the refusals.

Recordings are 4 s (MCAP) and 3 s (sqlite3) of the identification experiment on Case 1 with the
dead-zone b1 = -3, b2 = 4, the 16-bit encoder one period late; identify fits their first 70 %.
"""
import contextlib
import io
import math

import pytest
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from pm_joint_ros import identify
from pm_joint_ros.core.scenarios import load_scenario
from pm_joint_ros.core.tuning import load_tune_file
from pm_joint_ros.core.uncertainty import load_uncertainty_set
from pm_joint_ros.ros.bag import BagWriter
from pm_joint_ros.ros.sil_run import run_sil

from ros_harness import new_domain_id
from scenario_runs import CONFIG

EXPERIMENT = CONFIG / 'identification' / 'case1_identification.yaml'
TUNE = CONFIG / 'tune' / 'realistic_joint.yaml'     # 8 gains, 64 draws, 300 certified


@pytest.fixture(scope='module')
def mcap_recording(tmp_path_factory):
    bag = tmp_path_factory.mktemp('identify_mcap') / 'bag'
    run_sil(EXPERIMENT, 4.0, domain_id=new_domain_id(), bag=bag)
    return bag


@pytest.fixture(scope='module')
def sqlite_recording(tmp_path_factory):
    bag = tmp_path_factory.mktemp('identify_sqlite') / 'bag'
    run_sil(EXPERIMENT, 3.0, domain_id=new_domain_id(), bag=bag, storage='sqlite3')
    return bag


def identify_main(*args: str):
    """identify's status and its stderr."""
    errors = io.StringIO()
    with contextlib.redirect_stderr(errors), contextlib.redirect_stdout(io.StringIO()):
        status = identify.main([str(a) for a in args])
    return status, errors.getvalue()


def test_a_recording_gives_a_scenario_with_the_joints_deadzone_and_encoder(
        mcap_recording, tmp_path):
    status, _ = identify_main(mcap_recording, '--out', tmp_path)
    assert status == 0
    plant = load_scenario(tmp_path / 'identified.yaml').plant
    assert abs(plant['deadzone_lower'] + 3.0) < 0.1 and abs(plant['deadzone_upper'] - 4.0) < 0.1
    assert plant['position_resolution'] == 2 * math.pi / 65536
    assert plant['measurement_delay'] == 1 and plant['velocity_measured'] is False
    assert load_uncertainty_set(tmp_path / 'sweep.yaml').runs == 100
    assert '![identification](identification.png)' in (tmp_path / 'report.md').read_text()


def test_two_recordings_mcap_and_sqlite3_are_fitted_together(
        mcap_recording, sqlite_recording, tmp_path):
    status, _ = identify_main(mcap_recording.parent, sqlite_recording, '--out', tmp_path)
    assert status == 0
    report = (tmp_path / 'report.md').read_text()
    assert 'identify_mcap' in report and 'identify_sqlite' in report


def test_a_check_recording_is_validated_but_not_fitted(
        mcap_recording, sqlite_recording, tmp_path):
    status, _ = identify_main(mcap_recording, '--check', sqlite_recording, '--out', tmp_path)
    assert status == 0
    report = (tmp_path / 'report.md').read_text()
    assert '1 recording(s)' in report and '| identify_sqlite' in report   # validated only


def test_bars_and_a_tune_file_give_a_tune_yaml_over_the_sweep_that_tune_reads(
        mcap_recording, tmp_path):
    status, _ = identify_main(mcap_recording, '--out', tmp_path, '--bars',
                              'rms_e1_ss=1e-3,tv_u_ss=20', '--tune', TUNE)
    assert status == 0
    settings = load_tune_file(tmp_path / 'tune.yaml')
    assert settings.uset.path == tmp_path / 'sweep.yaml'
    assert settings.uset.bars == {'rms_e1_ss': 1e-3, 'tv_u_ss': 20.0}
    assert settings.uset.runs == 300 and len(settings.gains) == 8   # the 300 certified draws


def test_bars_that_are_no_numbers_are_refused_in_one_line(tmp_path):
    status, errors = identify_main(tmp_path / 'none', '--bars', 'rms_e1_ss=small')
    assert status == 2 and len(errors.strip().splitlines()) == 1
    assert "'rms_e1_ss' = 'small': expected a finite number" in errors


def test_a_residual_above_the_bound_writes_the_report_but_no_scenario(mcap_recording, tmp_path):
    status, errors = identify_main(mcap_recording, '--out', tmp_path, '--max-residual', '0.5')
    assert status == 1 and len(errors.strip().splitlines()) == 1
    assert 'floor' in errors and not (tmp_path / 'identified.yaml').exists()
    assert (tmp_path / 'report.md').is_file()


def test_a_bag_without_voltage_command_is_refused_in_one_line(tmp_path):
    writer = BagWriter(tmp_path / 'bag')
    writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState', [QoSProfile(depth=10)])
    msg = JointState(name=['pm_joint'], position=[0.0])
    writer.write('/joint_states', 0, serialize_message(msg))
    writer.close()
    status, errors = identify_main(tmp_path / 'bag', '--out', tmp_path / 'out')
    assert status == 2 and len(errors.strip().splitlines()) == 1
    assert 'voltage_command' in errors


def test_a_recording_too_short_to_fit_is_refused_in_one_line(sqlite_recording, tmp_path):
    status, errors = identify_main(sqlite_recording, '--validation', '0.5', '--out', tmp_path)
    assert status == 2 and len(errors.strip().splitlines()) == 1
    assert 'at least 2 s' in errors
