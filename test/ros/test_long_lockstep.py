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

"""A long lockstep run through the nodes (marker slow: run with ``tools/run_tests.sh -m slow``)."""
import numpy as np
import pytest

from pm_joint_ros.ros.sil_run import run_sil
from scenario_runs import CONFIG, rms_between

pytestmark = pytest.mark.slow


def test_five_minutes_of_lockstep_through_the_nodes_do_not_decay(domain_id):
    """The last minute tracks within 2x of seconds 5-60 (measured 1.72x), every instant in."""
    result = run_sil(CONFIG / 'case1_deadzone.yaml', 300.0, domain_id=domain_id,
                     executor_kind='events')        # 3x faster; equal to the single-threaded
    trace = result.samples.trace()
    assert trace['t'].size == 300_000 and np.isfinite(trace['e1']).all()
    assert rms_between(trace, 240.0, 300.0) <= 2 * rms_between(trace, 5.0, 60.0)
