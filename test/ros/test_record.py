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

"""Recording, plotting and the run folder, over real rclpy and DDS.

Bags are read back with readers independent of the writer (rosbags): MCAP with the ``mcap``
library and its ROS 2 decoder, sqlite3 with rosbags' reader. Runs are 0.5 s of Case 1 with
dead-zone at 1 kHz: 500 control instants.
"""
import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import matplotlib.figure
import pytest
import yaml
from mcap.exceptions import EndOfFile
from mcap.reader import NonSeekingReader, make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from pm_joint_ros import plot, sil, study
from pm_joint_ros.ros.bag import BagWriter, read_run
from pm_joint_ros.core.metrics import METRIC_KEYS
from pm_joint_ros.core.run_samples import RunSamples
from pm_joint_ros.ros.interface import STREAM_QOS
from pm_joint_ros.ros.sil_run import run_sil
from pm_joint_ros.ros.spinning import shut_down, spin_until, wait_until

from ros_harness import new_domain_id, ros_context
from scenario_runs import CONFIG, scenario

CASE1 = CONFIG / 'case1_deadzone.yaml'
RUN_TOPICS = {'/joint_states': 'sensor_msgs/msg/JointState',
              '/voltage_command': 'std_msgs/msg/Float64',
              '/actuator_output': 'std_msgs/msg/Float64',
              '/reference': 'sensor_msgs/msg/JointState',
              '/controller_state': 'std_msgs/msg/Float64MultiArray',
              '/clock': 'rosgraph_msgs/msg/Clock'}
RECORDED = {**RUN_TOPICS, '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray'}


def assert_recorded(topics: dict) -> None:
    """Every run topic with its type, and besides them only the nodes' diagnostics.

    A run shorter than their 1 s period of wall time may not have published diagnostics yet.
    """
    assert RUN_TOPICS.items() <= topics.items() <= RECORDED.items()


WAIT = 60.0   # s: hang guard for subprocesses, not a timing
DURATION = 0.5     # s simulated per recorded run
INSTANTS = 500     # control instants in it, at 1 kHz


@pytest.fixture(scope='module')
def mcap_run(tmp_path_factory):
    """A run recorded in process to MCAP: the live result and the bag."""
    bag = tmp_path_factory.mktemp('mcap_run') / 'bag'
    return run_sil(CASE1, DURATION, domain_id=new_domain_id(), bag=bag), bag


@pytest.fixture(scope='module')
def sqlite_run(tmp_path_factory):
    """A run recorded in process to sqlite3."""
    bag = tmp_path_factory.mktemp('sqlite_run') / 'bag'
    return run_sil(CASE1, DURATION, domain_id=new_domain_id(), bag=bag, storage='sqlite3'), bag


@pytest.fixture(scope='module')
def run_folder(tmp_path_factory):
    """``sil case1_deadzone --duration 1 --record --out DIR``: the folder and what it printed."""
    out = tmp_path_factory.mktemp('sil') / 'run'
    printed = io.StringIO()
    os.environ['ROS_DOMAIN_ID'] = str(new_domain_id())
    try:
        with contextlib.redirect_stdout(printed):
            status = sil.main([str(CASE1), '--duration', str(DURATION), '--record', '--out',
                               str(out)])
    finally:
        del os.environ['ROS_DOMAIN_ID']
    assert status == 0
    return out, printed.getvalue()


def mcap_messages(bag: Path):
    """(topic, schema name, log time, publish time, decoded message) in file order."""
    with open(bag / 'bag.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(c.topic, s.name, m.log_time, m.publish_time, d)
                for s, c, m, d in reader.iter_decoded_messages(log_time_order=False)]


def stamp_ns(stamp) -> int:
    return stamp.sec * 10**9 + stamp.nanosec


# --- recorded SIL run, MCAP, read with the mcap library ---------------------------------------

def test_mcap_bag_has_every_run_topic_with_its_type(mcap_run):
    _, bag = mcap_run
    assert_recorded({topic: schema for topic, schema, *_ in mcap_messages(bag)})


def test_mcap_bag_counts_equal_what_the_monitor_received(mcap_run):
    result, bag = mcap_run
    counts = Counter(topic for topic, *_ in mcap_messages(bag))
    assert result.samples.instants() == INSTANTS
    assert {t: counts[f'/{t}'] for t in result.counts} == result.counts
    assert counts['/clock'] == counts['/joint_states']   # the plant publishes them in pairs


def test_mcap_bag_values_equal_the_live_ones(mcap_run):
    # The live result keeps the run's instants; the bag also has what came after (the counts
    # test shows it is all the monitor got): the controller may serve the final state.
    result, bag = mcap_run
    messages = mcap_messages(bag)
    by_topic = {topic: [d for t, _, _, _, d in messages if t == topic] for topic in RUN_TOPICS}
    assert [m.data for m in by_topic['/voltage_command']][:INSTANTS] == result.samples.commands
    assert [m.data for m in by_topic['/actuator_output']] == result.samples.outputs
    assert {stamp_ns(m.header.stamp): (m.position[0], m.velocity[0])
            for m in by_topic['/joint_states']} == result.samples.states
    assert [(stamp_ns(m.header.stamp), m.position[0], m.velocity[0])
            for m in by_topic['/reference']][:INSTANTS] == result.samples.references
    assert len(result.samples.commands) == len(result.samples.references) == INSTANTS
    last = by_topic['/controller_state'][-1]
    assert dict(zip((d.label for d in last.layout.dim), last.data)) == \
        result.samples.controller_state


def test_mcap_bag_receive_timestamps_never_go_back(mcap_run):
    _, bag = mcap_run
    times = [log_time for _, _, log_time, _, _ in mcap_messages(bag)]
    assert all(a <= b for a, b in zip(times, times[1:]))
    assert times[-1] - times[0] <= DURATION * 1e9     # simulated receive time, within the run


def test_bag_metadata_is_version_9_with_the_offered_qos(mcap_run):
    _, bag = mcap_run
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert (info['version'], info['storage_identifier']) == (9, 'mcap')
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    assert set(RUN_TOPICS) <= set(topics) <= set(RECORDED)
    for name in RUN_TOPICS:
        topic = topics[name]
        qos, = topic['topic_metadata']['offered_qos_profiles']    # one publisher each
        assert (qos['reliability'], qos['durability']) == ('reliable', 'volatile'), name
        assert topic['topic_metadata']['type_description_hash'].startswith('RIHS01_')


# --- recorded SIL run, sqlite3, read with rosbags ------------------------------------------

def test_sqlite3_bag_counts_and_values_equal_the_live_ones(sqlite_run):
    result, bag = sqlite_run
    assert yaml.safe_load((bag / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']['storage_identifier'] == 'sqlite3'
    with Reader(bag) as reader:
        assert_recorded({c.topic: c.msgtype for c in reader.connections})
        commands = [c for c in reader.connections if c.topic == '/voltage_command']
        values = [deserialize_message(bytes(data), Float64).data
                  for _, _, data in reader.messages(connections=commands)]
    assert values[:INSTANTS] == result.samples.commands
    assert len(values) == result.counts['voltage_command']
    assert read_run(bag).collector.counts == result.counts


# --- metrics from the bag are the live ones ------------------------------------------------

def test_in_lockstep_a_command_the_plant_never_applied_is_no_instant():
    # The run's end: the state at 1 ms was served, but the plant stopped before applying it.
    messages = dict(states={0: (1.0, 0.0), 10**6: (0.9, -0.1)},
                    references=[(0, 1.0, 0.0), (10**6, 1.0, 0.0)], commands=[5.0, 6.0],
                    outputs=[1.0])
    assert RunSamples(**messages, lockstep=True).instants() == 1
    assert RunSamples(**messages, lockstep=False).instants() == 2    # wall: outputs may be fewer


def test_metrics_from_the_bag_equal_the_live_metrics_exactly(mcap_run):
    result, bag = mcap_run
    assert read_run(bag).collector.samples.metrics() == result.metrics


def test_plot_metrics_equal_the_metrics_sil_printed_and_wrote(run_folder, tmp_path):
    out, printed = run_folder
    assert plot.main([str(out), '--out', str(tmp_path)]) == 0
    live = json.loads((out / 'metrics.json').read_text())
    from_bag = json.loads((tmp_path / 'metrics.json').read_text())
    assert {k: from_bag[k] for k in METRIC_KEYS} == {k: live[k] for k in METRIC_KEYS}
    assert (from_bag['scenario'], from_bag['duration']) == ('case1_deadzone', DURATION)
    assert f"{live['max_u']:.3g}" in printed


# --- the run folder -------------------------------------------------------------------------

def test_sil_record_writes_bag_figure_metrics_and_report_and_lists_them(run_folder):
    out, printed = run_folder
    assert (out / 'bag' / 'metadata.yaml').is_file() and (out / 'bag' / 'bag.mcap').is_file()
    assert (out / 'figures' / 'run.png').stat().st_size > 20_000
    report = (out / 'report.md').read_text()
    for text in ('# SIL run: case1_deadzone, adaptive_nn', 'case1_deadzone.yaml',
                 '`deadzone_lower = -3`', '`alpha = 0.1`', '`time_mode = sim`', '| `rms_e1` |',
                 '](figures/run.png)', 'ros2 bag info'):
        assert text in report, text
    lines = printed.splitlines()
    assert lines[-6].endswith(f'Run folder {out}/:')
    assert [line.split()[0] for line in lines[-5:]] == [
        'bag/bag.mcap', 'bag/metadata.yaml', 'figures/run.png', 'metrics.json', 'report.md']


def test_sil_refuses_to_record_over_an_existing_bag(run_folder, capsys):
    out, _ = run_folder
    assert sil.main([str(CASE1), '--duration', str(DURATION), '--record', '--out', str(out)]) == 2
    assert 'exists already' in capsys.readouterr().err


# --- the plot command -----------------------------------------------------------------------

@pytest.fixture
def drawn(monkeypatch):
    """The line data of every axes of every figure saved: title -> {label: (x, y)}."""
    axes = {}
    save = matplotlib.figure.Figure.savefig

    def spy(fig, *args, **kwargs):
        for ax in fig.axes:
            axes[ax.get_title()] = {line.get_label(): (line.get_xdata(), line.get_ydata())
                                    for line in ax.get_lines()}
        return save(fig, *args, **kwargs)
    monkeypatch.setattr(matplotlib.figure.Figure, 'savefig', spy)
    return axes


def test_plot_draws_the_bags_data_over_its_time_range(mcap_run, tmp_path, drawn):
    result, bag = mcap_run
    written = plot.plot([bag], tmp_path)
    image = next(p for p in written if p.suffix == '.png')
    assert image.stat().st_size > 20_000
    x, y = drawn['tracking'][r'$y_1 = \theta$']
    assert (x[0], x[-1], len(x)) == (0.0, pytest.approx(DURATION - 1e-3, abs=1e-12), INSTANTS)
    trace = result.samples.trace()
    assert list(y) == list(trace['y1'])
    x, u = drawn['actuator']['input u']
    assert list(u) == result.samples.commands[:INSTANTS]


def test_plot_writes_pdf_when_asked(mcap_run, tmp_path):
    _, bag = mcap_run
    image, = (p for p in plot.plot([bag], tmp_path, 'pdf') if p.suffix == '.pdf')
    assert image.read_bytes().startswith(b'%PDF')


def test_plot_of_two_bags_overlays_one_line_per_run(mcap_run, sqlite_run, tmp_path, drawn):
    written = plot.plot([mcap_run[1], sqlite_run[1]], tmp_path)
    names = {p.name for p in written}
    for key in ('y1', 'e1', 'y2', 'u', 'v'):
        assert f'overlay_{key}.png' in names
    assert len(drawn['actuator input per run']) == 2


def test_plot_of_a_study_draws_its_traces_and_overlays_the_controllers(tmp_path, drawn):
    study_out, out = tmp_path / 'study', tmp_path / 'plots'
    assert study.main(['--duration', str(DURATION), '--scenario', 'case1_deadzone',
                       '--controller', 'pd:default', '--controller', 'adaptive_nn:default',
                       '--no-figures',
                       '--out', str(study_out)]) == 0
    assert plot.main([str(study_out), '--out', str(out), '--format', 'svg']) == 0
    assert {p.name for p in out.iterdir()} == {
        'case1_deadzone_pd_default.svg', 'case1_deadzone_adaptive_nn_default.svg', 'metrics.json',
        *(f'case1_deadzone_overlay_{key}.svg' for key in ('y1', 'e1', 'y2', 'u', 'v'))}
    assert (out / 'case1_deadzone_pd_default.svg').read_bytes().startswith(b'<?xml')
    offline = study.run(scenario('case1_deadzone'), 'pd:default', DURATION).trace
    x, e1 = drawn['tracking error per controller, case1_deadzone']['pd:default']
    assert list(x) == list(offline['t'].astype('float32'))
    assert list(e1) == list(offline['e1'].astype('float32'))
    assert json.loads((out / 'metrics.json').read_text()) == \
        json.loads((study_out / 'study.json').read_text())


def test_plot_refuses_a_bag_without_the_run_topics_in_one_line(tmp_path):
    bag = BagWriter(tmp_path / 'clock_only')
    bag.add_topic('/clock', 'rosgraph_msgs/msg/Clock', [])
    bag.write('/clock', 0, serialize_message(Clock()))
    bag.close()
    done = subprocess.run([sys.executable, '-m', 'pm_joint_ros.plot', str(bag.path), '--out',
                           str(tmp_path / 'out')], capture_output=True, text=True, timeout=WAIT)
    assert done.returncode == 2
    message = done.stderr.strip()
    assert '\n' not in message and 'Traceback' not in message
    assert 'no topic joint_states, reference, voltage_command, actuator_output' in message
    assert not (tmp_path / 'out').exists()


# --- interruption -----------------------------------------------------------------------------

def start(args, domain: int) -> subprocess.Popen:
    """A command of this package in its own process group (signal the group: design §8)."""
    return subprocess.Popen([sys.executable, '-m', *args], env={**os.environ,
                            'ROS_DOMAIN_ID': str(domain)}, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def flushed(path: Path) -> Counter:
    """Messages per topic in an MCAP file as a reader finds them now, summary or not."""
    counts: Counter = Counter()
    if not path.is_file():
        return counts
    with open(path, 'rb') as f:
        with contextlib.suppress(EndOfFile):
            for _, channel, _ in NonSeekingReader(f).iter_messages(log_time_order=False):
                counts[channel.topic] += 1
    return counts


def wait_for(condition) -> bool:
    """Poll ``condition`` (a file another process writes) until it holds; False after WAIT s."""
    return wait_until(condition, WAIT, lambda: time.sleep(0.1))


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_signalled_sil_record_closes_the_bag_with_the_run_so_far(tmp_path, signum):
    out = tmp_path / 'run'
    child = start(['pm_joint_ros.sil', str(CASE1), '--duration', '60', '--record', '--out',
                   str(out)], new_domain_id())
    try:
        assert wait_for(lambda: flushed(out / 'bag' / 'bag.mcap')['/voltage_command'] >= 100)
        os.killpg(child.pid, signum)
        _, stderr = child.communicate(timeout=WAIT)
    finally:
        if child.poll() is None:
            os.killpg(child.pid, signal.SIGKILL)
    assert child.returncode == 130, stderr
    live = json.loads((out / 'metrics.json').read_text())
    run = read_run(out / 'bag')
    instants = run.collector.samples.instants()
    assert 100 <= instants < 60000
    assert live['duration'] == pytest.approx(instants / 1000.0, abs=1e-12)
    assert {k: live[k] for k in METRIC_KEYS} == run.collector.samples.metrics()
    assert Counter(t for t, *_ in mcap_messages(out / 'bag'))['/voltage_command'] == \
        run.topics['/voltage_command'][1]


def test_record_refuses_an_unknown_storage_in_one_line(tmp_path, domain_id):
    done = subprocess.run([sys.executable, '-m', 'pm_joint_ros.record', '--ros-args', '-p',
                           'storage:=zip', '-p', f'output:={tmp_path / "bag"}'],
                          env={**os.environ, 'ROS_DOMAIN_ID': str(domain_id)},
                          capture_output=True, text=True, timeout=WAIT)
    assert (done.returncode, done.stderr) == (
        2, "record: recorder: parameter 'storage' = 'zip' is not allowed: expected one of mcap, "
        "sqlite3\n")
    assert not (tmp_path / 'bag').exists()


def record_50_commands(tmp_path: Path, domain: int):
    """A ``record`` process recording 50 voltage_command values published from here, flushed."""
    output = tmp_path / 'bag'
    child = start(['pm_joint_ros.record', '--ros-args', '--params-file', str(CASE1), '-p',
                   f'output:={output}'], domain)
    with ros_context(domain) as context:
        node = Node('commander', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            publisher = node.create_publisher(Float64, 'voltage_command', STREAM_QOS)
            assert spin_until(executor, lambda: publisher.get_subscription_count() >= 1, WAIT)
            for i in range(50):
                publisher.publish(Float64(data=i / 8.0))
            assert wait_for(lambda: flushed(output / 'bag.mcap')['/voltage_command'] == 50)
            type_hash = str(node.get_publishers_info_by_topic('/voltage_command')[0]
                            .topic_type_hash)
        finally:
            shut_down(executor, [node])
    return child, output, type_hash


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_signalled_record_closes_the_bag_with_every_message(tmp_path, domain_id, signum):
    child, bag, type_hash = record_50_commands(tmp_path, domain_id)
    os.killpg(child.pid, signum)
    _, stderr = child.communicate(timeout=WAIT)
    assert child.returncode == 0, stderr
    assert f'wrote {bag}: 50 messages on 1 topics' in stderr
    values = [d.data for t, _, _, _, d in mcap_messages(bag) if t == '/voltage_command']
    assert values == [i / 8.0 for i in range(50)]
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    topic, = info['topics_with_message_count']
    assert topic['message_count'] == 50
    assert topic['topic_metadata']['type_description_hash'] == type_hash


def test_a_killed_recorder_leaves_every_flushed_message_readable(tmp_path, domain_id):
    child, bag, _ = record_50_commands(tmp_path, domain_id)
    os.killpg(child.pid, signal.SIGKILL)
    child.communicate(timeout=WAIT)
    assert not (bag / 'metadata.yaml').exists()          # no close: no summary, no metadata
    assert flushed(bag / 'bag.mcap') == {'/voltage_command': 50}
