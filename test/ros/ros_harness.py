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

"""Helpers of the ROS tests: a domain and a context of their own, the counters of diagnostics."""
import contextlib
import itertools
import os
from pathlib import Path
from typing import Dict, Iterator, Optional

from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.context import Context

# ROS tests: every test its own domain and context, discovery on this host only
# (docs/design.md §8).
# PM_TEST_DOMAINS=FIRST:COUNT chooses the domain ids, so that suites run side by side on one
# host stay apart.
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
_FIRST, _COUNT = (int(x) for x in os.environ.get('PM_TEST_DOMAINS', '10:90').split(':'))
_domains = itertools.count()


def new_domain_id() -> int:
    return _FIRST + next(_domains) % _COUNT


@contextlib.contextmanager
def ros_context(domain: int, params_file: Optional[Path] = None) -> Iterator[Context]:
    """An initialized rclpy Context, shut down on the way out whatever happens."""
    context = Context()
    args = ['--ros-args', '--params-file', str(params_file)] if params_file else None
    rclpy.init(args=args, context=context, domain_id=domain)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


def counters_of(msg: DiagnosticArray) -> Dict[str, int]:
    """The counters of the first status of a diagnostics message."""
    return {kv.key: int(kv.value) for kv in msg.status[0].values}
