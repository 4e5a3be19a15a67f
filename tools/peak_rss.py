#!/usr/bin/env python3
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

"""Run a command and print the peak resident memory of its whole process tree, summed.

``/usr/bin/time -v`` gives the largest single process of a tree; a sweep on Dask is a tree (the
command, each worker process, a spawn helper), so this samples the resident set of every
process of the tree every 0.25 s (psutil, which distributed requires) and prints to stderr the
largest sum seen and each process's own peak. Usage (docs/sweeps.md):

    .venv/bin/python tools/peak_rss.py .venv/bin/sweep SWEEP.yaml --workers 1
"""
import subprocess
import sys
import time
from typing import Dict, List, Tuple

import psutil

INTERVAL = 0.25    # s between samples


def sample(root: psutil.Process) -> Dict[int, Tuple[int, str]]:
    """Resident bytes and command line of every live process of the tree below ``root``."""
    found: Dict[int, Tuple[int, str]] = {}
    for process in [root] + root.children(recursive=True):
        try:
            found[process.pid] = (process.memory_info().rss, ' '.join(process.cmdline()[:3]))
        except psutil.Error:          # ended between the listing and the reading
            pass
    return found


def main(command: List[str]) -> int:
    child = subprocess.Popen(command)
    root = psutil.Process(child.pid)
    peak_sum, peak_processes = 0, 0
    peaks: Dict[int, Tuple[int, str]] = {}
    while child.poll() is None:
        try:
            now = sample(root)
        except psutil.Error:          # the command itself has ended
            break
        total = sum(rss for rss, _ in now.values())
        if total > peak_sum:
            peak_sum, peak_processes = total, len(now)
        for pid, (rss, name) in now.items():
            if rss > peaks.get(pid, (0, ''))[0]:
                peaks[pid] = (rss, name)
        time.sleep(INTERVAL)
    status = child.wait()
    print(f'peak_rss: {peak_sum / 2**20:.0f} MiB summed over {peak_processes} processes',
          file=sys.stderr)
    for pid, (rss, name) in sorted(peaks.items(), key=lambda item: -item[1][0]):
        print(f'peak_rss:   pid {pid}: {rss / 2**20:.0f} MiB  {name[-70:]}', file=sys.stderr)
    return status


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
