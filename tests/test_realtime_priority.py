"""The ``realtime_priority`` parameter of run_node: every thread of a running node, or refused.

The priorities are the kernel's (sched_getscheduler per thread of the node's process), read
once the node answers a setpoint: the middleware's threads exist by then.
"""

from excavator_ros_common.realtime import fifo_priorities
import pytest
from sensor_msgs.msg import JointState
from topic_support import send_setpoint_until, wait_for
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

PRIORITY = 7


def _answered_setpoint(launch, test_node, *arguments):
    """Start dynamics_node with ``arguments``; return it once it answered one setpoint."""
    torques = []
    test_node.create_subscription(JointState, '/excavator/joint_torques', torques.append, 10)
    publisher = test_node.create_publisher(JointTrajectory, '/excavator/joint_setpoints', 10)
    node = launch('excavator_dynamics', 'dynamics_node', *arguments)
    assert wait_for(lambda: publisher.get_subscription_count() >= 1, 20.0), node.output()
    setpoint = JointTrajectory(joint_names=['boom', 'arm', 'bucket'], points=[
        JointTrajectoryPoint(positions=[-0.2, -0.45, -0.3], velocities=[0.0] * 3,
                             accelerations=[0.0] * 3)])
    assert send_setpoint_until(publisher, setpoint, lambda: torques), node.output()
    return node


def test_every_thread_of_a_node_runs_at_the_priority_asked_for(launch, test_node):
    node = _answered_setpoint(launch, test_node, '-p', f'realtime_priority:={PRIORITY}')
    if 'refused by the OS' in node.output():
        pytest.skip('this machine refuses SCHED_FIFO to the node')
    priorities = fifo_priorities(node.pid)
    assert len(priorities) > 3 and set(priorities.values()) == {PRIORITY}, priorities
    assert f'every thread under SCHED_FIFO at priority {PRIORITY}' in node.output()


def test_by_default_no_thread_is_real_time(launch, test_node):
    node = _answered_setpoint(launch, test_node)
    assert set(fifo_priorities(node.pid).values()) == {0}
    assert 'SCHED_FIFO' not in node.output()


def test_a_priority_out_of_range_is_refused_by_name_with_exit_code_2(launch):
    node = launch('excavator_dynamics', 'dynamics_node', '-p', 'realtime_priority:=100')
    assert node.wait(30.0) == 2
    assert 'realtime_priority' in node.output() and 'Traceback' not in node.output()
