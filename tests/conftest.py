"""Fixtures for topic-level tests: installed nodes as processes, and a test node."""

import os

from excavator_bringup import processes
import pytest
from topic_support import spun_node

assert os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') == 'LOCALHOST', \
    'run the tests through scripts/test.sh: DDS must stay on this machine'


@pytest.fixture
def launch(tmp_path):
    """Start installed nodes, each in its own process group; all are stopped at teardown."""
    started = []

    def start(package, executable, *ros_args):
        arguments = ['--ros-args', *ros_args] if ros_args else []
        log_path = tmp_path / f'{executable}_{len(started)}.log'
        started.append(processes.start(package, executable, arguments, log_path=log_path))
        return started[-1]

    yield start
    for process in reversed(started):
        process.stop()


@pytest.fixture
def test_node():
    """An rclpy node spun in a background thread, in a context of its own."""
    with spun_node() as node:
        yield node
