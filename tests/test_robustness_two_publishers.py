"""hydraulics_node with two publishers on an input topic pairs nothing and WARNs on /diagnostics.

Two dynamics_node instances answer the same setpoint stamps; paired by stamp alone, one model's
torques would meet the other's cylinders. Messages carry no publisher identity, so the node
pairs nothing while a topic has more than one publisher, and resumes once it has one again.
"""

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticStatus
from excavator_msgs.msg import HydraulicState
from sensor_msgs.msg import JointState

from topic_support import diagnostic_statuses, wait_for

TORQUES, CYLINDERS = '/excavator/joint_torques', '/excavator/cylinders'
HYDRAULIC_STATE = '/excavator/hydraulic_state'


def _state(stamp, names, velocity, effort) -> JointState:
    message = JointState(name=names, position=[0.0] * 3, velocity=velocity, effort=effort)
    message.header.stamp = stamp
    return message


def _torques(stamp, scale=1.0):
    return _state(stamp, ['boom', 'arm', 'bucket'], [0.2, -0.4, 0.1],
                  [1.2e4 * scale, -3.0e3 * scale, 800.0 * scale])


def _cylinders(stamp, scale=1.0):
    return _state(stamp, ['boom_cylinder', 'arm_cylinder', 'bucket_cylinder'],
                  [0.05, -0.08, 0.0], [2.0e4 * scale, -1.5e4 * scale, 5.0e3 * scale])


def test_two_torque_publishers_pair_nothing_and_warn_then_one_publisher_pairs_again(
        launch, test_node):
    inputs = diagnostic_statuses(test_node, 'hydraulics_node: inputs')
    answers = []
    test_node.create_subscription(HydraulicState, HYDRAULIC_STATE, answers.append, 100)
    torque_a = test_node.create_publisher(JointState, TORQUES, 100)
    torque_b = test_node.create_publisher(JointState, TORQUES, 100)
    cylinder_a = test_node.create_publisher(JointState, CYLINDERS, 100)
    node = launch('excavator_hydraulics', 'hydraulics_node', '-p', 'diagnostics_rate_hz:=5.0')
    assert wait_for(lambda: all(p.get_subscription_count() >= 1
                                for p in (torque_a, torque_b, cylinder_a))
                    and test_node.count_publishers(HYDRAULIC_STATE) >= 1, 20.0), node.output()

    def latest(key):
        values = {kv.key: kv.value for kv in inputs[-1].values} if inputs else {}
        return int(values.get(key, -1))
    # A reader drops data from a writer it has not matched yet, though the writer has matched
    # it: publish only once the node's readers count every publisher (their matched events).
    assert wait_for(lambda: (latest('torque_publisher_count'),
                             latest('cylinder_publisher_count')) == (2, 1), 20.0), node.output()
    stamp = TimeMsg(sec=200, nanosec=0)
    torque_b.publish(_torques(stamp, scale=3.0))  # the other model's answer to the same stamp
    cylinder_a.publish(_cylinders(stamp))
    torque_a.publish(_torques(stamp))

    assert wait_for(lambda: latest('ambiguous_dropped_count') >= 3, 10.0), (
        latest('ambiguous_dropped_count'), node.output())
    warning = inputs[-1]
    assert warning.level == DiagnosticStatus.WARN
    assert f'2 publishers on {TORQUES}' in warning.message, warning.message
    assert not answers

    test_node.destroy_publisher(torque_b)
    assert wait_for(lambda: inputs and inputs[-1].level == DiagnosticStatus.OK, 10.0), \
        inputs[-1].message
    again = TimeMsg(sec=201, nanosec=0)
    cylinder_a.publish(_cylinders(again))
    torque_a.publish(_torques(again))
    assert wait_for(lambda: answers, 10.0), node.output()
    assert [m.header.stamp for m in answers] == [again]
    assert node.poll() is None and 'Traceback' not in node.output()
