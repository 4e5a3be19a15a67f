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

"""The plant SIGKILLed and started again under a running controller, no ``~/reset``: N runs.

    .venv/bin/python tools/restart_runs.py [--runs 20] [--domain 110] [--no-kill]
        [--scenario config/case1_valve.yaml] [--busy 2] [--plant NAME:=VALUE ...] [--out DIR]

docs/actuator_sensor.md §10. Per run, in a ROS domain of its own: a recorder, the plant and the
controller of the scenario file at 500 Hz (``state_timeout`` 0.3 s), each its own process, beside
``--busy`` processes that spin on a core each (none by default); after ``--before`` s the plant is
SIGKILLed, 1 s later started again, and the run goes on ``--after`` s. Everything is judged from
the recorder's bag afterwards (no live listener to fall behind): e1 at each instant that has both
the state (the true one where the plant publishes it) and the controller's reference. A line per
run: RMS of e1 in the 5 s before the kill and per 5 s from the new plant's first state, how long
the new plant ran before the first command it applied (its first ``actuator_output``), the states
more than 0.1 s apart after the restart (stalls), the controller's counters; pass: RMS of e1 within
2e-3 rad over 25-30 s after the new plant's first state; ran away: a window from 5 s on beyond 1
rad. Then the counts and the load average. Logs and bags stay in ``--out``.
``--no-kill``: the control, the same runs without the kill, judged from 1 s after its instant.
"""
import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Sequence, Tuple

import numpy as np

from pm_joint_ros.ros.processes import start_node

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / 'config' / 'case1_valve.yaml'
BUSY = 'while True: pass'   # a process that keeps one core busy
RATE = 500.0           # Hz: control and state publish rate, as the SIL tests
WINDOW = 5.0           # s per RMS window
BY = 30.0              # s after the new plant's first state: the last window ends here
RETRACKED = 2e-3       # rad: RMS of e1 over the last window that passes
RAN_AWAY = 1.0         # rad: RMS of e1 over a window beyond which the run ran away
STALL = 0.1            # s between two states that counts as a stall


def start(module: str, scenario: Path, domain: int, log: Path,
          *params: str) -> subprocess.Popen:
    return start_node(module, scenario, params, domain, output=log.open('w'), rate=RATE)


def stop(child: subprocess.Popen) -> None:
    if child.poll() is None:
        os.killpg(child.pid, signal.SIGINT)
    try:
        child.wait(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)
        child.wait()


def read_bag(bag: Path):
    """A bag's states, references, actuator_output times and the controller's last counters.

    States as (receive ns, stamp ns, position): the true position where the plant published it
    (``true_joint_states``, a scenario whose sensor is not exact: ``joint_states`` is its
    measurement then, late and quantized), else the measured one. References as stamp ->
    theta_d.
    """
    from rclpy.serialization import deserialize_message
    from rclpy.time import Time
    from rosbags.rosbag2 import Reader

    from pm_joint_ros.ros.interface import DIAGNOSTICS, TRUE_JOINT_STATES
    from pm_joint_ros.ros.recorder import RECORDED_TYPES
    states, truth, reference, outputs, counters = [], {}, {}, [], {}
    with Reader(bag) as reader:
        for connection, received, data in reader.messages():
            name = connection.topic.rsplit('/', 1)[-1]
            if name not in ('joint_states', TRUE_JOINT_STATES, 'reference', 'actuator_output',
                            DIAGNOSTICS):
                continue
            msg = deserialize_message(bytes(data), RECORDED_TYPES[name])
            if name == 'actuator_output':
                outputs.append(received)
            elif name == DIAGNOSTICS:
                status = msg.status[0]
                if status.name.endswith('controller'):
                    counters = {v.key: v.value for v in status.values}
            else:
                stamp = Time.from_msg(msg.header.stamp).nanoseconds
                if name == 'joint_states':
                    states.append((received, stamp, msg.position[0]))
                elif name == TRUE_JOINT_STATES:
                    truth[stamp] = msg.position[0]
                else:
                    reference[stamp] = msg.position[0]
    if truth:
        states = [(received, stamp, truth[stamp]) for received, stamp, _ in states
                  if stamp in truth]
    return states, reference, np.array(outputs), counters


def rms_e1(states, reference, start: int, end: int):
    e1 = np.array([p - reference[s] for _, s, p in states if start <= s < end and s in reference])
    return (float(np.sqrt(np.mean(e1 ** 2))) if e1.size else float('nan')), e1.size


def one_run(index: int, scenario: Path, domain: int, out: Path, before: float, after: float,
            kill: bool = True, plant_params: Sequence[str] = ()) -> Tuple[bool, bool]:
    """One run, its line printed; whether it passed, whether it ran away."""
    folder = out / f'run_{index:02d}'
    folder.mkdir(parents=True)
    load = os.getloadavg()[0]
    recorder = start('record', scenario, domain, folder / 'recorder.log',
                     f"output:={folder / 'bag'}")
    time.sleep(2.0)
    plant = start('plant', scenario, domain, folder / 'plant.log', *plant_params)
    controller = start('controller', scenario, domain, folder / 'controller.log',
                       'state_timeout:=0.3')
    time.sleep(before)
    if kill:
        os.killpg(plant.pid, signal.SIGKILL)
        plant.wait()
    killed = time.time_ns()
    time.sleep(1.0)
    if kill:
        plant = start('plant', scenario, domain, folder / 'plant_restarted.log', *plant_params)
    time.sleep(after)
    for child in (controller, plant, recorder):
        stop(child)
    load = max(load, os.getloadavg()[0])
    states, reference, outputs, counters = read_bag(folder / 'bag')
    new = [(received, stamp) for received, stamp, _ in states
           if stamp > killed + (0 if kill else int(1e9))]
    if not new:
        print(f'run {index:2d}: no state of the new plant in the bag; load {load:.1f}',
              flush=True)
        return False, False
    first_received, first = min(new, key=lambda x: x[1])
    width = int(WINDOW * 1e9)
    windows = [rms_e1(states, reference, s, s + width)
               for s in range(first, first + int(BY * 1e9), width)]
    heard = outputs[outputs > first_received]
    deaf = (heard[0] - first_received) / 1e9 if heard.size else float('nan')
    gaps = np.diff([s for _, s in sorted(new, key=lambda x: x[1])]) / 1e9
    stalls = gaps[gaps > STALL]
    rms, instants = windows[-1]
    passed = instants > WINDOW * RATE / 2 and rms <= RETRACKED
    ran_away = not all(r <= RAN_AWAY for r, _ in windows[1:])
    verdict = ('pass' if passed else 'FAIL') + ('; RAN AWAY' if ran_away else '')
    print(f'run {index:2d}: {verdict}; e1 RMS (rad) 5 s before the kill '
          f'{rms_e1(states, reference, killed - width, killed)[0]:.3g}, per 5 s from the new '
          f"plant's first state {', '.join(f'{r:.3g} ({n})' for r, n in windows)}; first "
          f'command applied {deaf:.3f} s after its first state; {stalls.size} stalls > '
          f'{STALL} s (longest {stalls.max() if stalls.size else 0.0:.2f} s); controller '
          f"restarts {counters.get('adaptation_restarts')} holds "
          f"{counters.get('adaptation_holds')} state_timeouts {counters.get('state_timeouts')}"
          f"; load average up to {load:.1f}", flush=True)
    return passed, ran_away


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=20)
    parser.add_argument('--domain', type=int, default=110, help='the first run\'s ROS domain; '
                        'run i uses domain + i')
    parser.add_argument('--before', type=float, default=20.0,
                        help='s from the start to the kill')
    parser.add_argument('--after', type=float, default=BY + 4.0,
                        help='s the run goes on after the plant is started again')
    parser.add_argument('--no-kill', action='store_true', help='the control: the plant runs '
                        'on, judged from 1 s after the instant of the kill')
    parser.add_argument('--plant', nargs='*', default=[], metavar='NAME:=VALUE',
                        help="the plant's parameters beside the file's, e.g. "
                        'command_timeout:=0.05')
    parser.add_argument('--scenario', type=Path, default=SCENARIO, help='the scenario file '
                        f'(default: {SCENARIO.relative_to(ROOT)})')
    parser.add_argument('--busy', type=int, default=0, help='processes that each keep a core '
                        'busy throughout, as a loaded machine')
    parser.add_argument('--out', type=Path, default=None, help='logs and bags (default: a '
                        'new temporary folder)')
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix='restart_runs_'))
    print(f'{args.runs} runs of {args.scenario.name} beside {args.busy} busy processes, logs '
          f'and bags in {out}', flush=True)
    busy = [subprocess.Popen([sys.executable, '-c', BUSY]) for _ in range(args.busy)]
    try:
        results = [one_run(i, args.scenario, args.domain + i, out, args.before, args.after,
                           not args.no_kill, args.plant) for i in range(args.runs)]
    finally:
        for child in busy:
            child.kill()
            child.wait()
    passed, ran_away = (sum(r[k] for r in results) for k in (0, 1))
    print(f'{passed} of {args.runs} passed (RMS e1 <= {RETRACKED:g} rad over {BY - WINDOW:g}-'
          f'{BY:g} s after the first new state), {ran_away} ran away (a 5 s window from 5 s '
          f'on beyond {RAN_AWAY:g} rad); load average now '
          f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    return 0 if passed == args.runs else 1


if __name__ == '__main__':
    sys.exit(main())
