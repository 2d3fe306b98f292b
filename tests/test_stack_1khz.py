"""The three nodes as processes at 1 kHz: every setpoint comes out of hydraulics_node once."""

from collections import Counter

from excavator_msgs.msg import HydraulicState
from rclpy.qos import QoSProfile
from rclpy.time import Time
from topic_support import wait_for
from trajectory_msgs.msg import JointTrajectory

RATE_HZ = 1000.0
CYCLE_TIME_S = 2.0
# All that hydraulics_node publishes per answered pair: one message.
HYDRAULICS = ['/excavator/hydraulic_state']
# Deep enough to hold a whole cycle, so that a slow test executor cannot lose a message.
DEPTH = 5000


def test_no_setpoint_is_lost_at_1_khz_through_all_three_nodes(launch, test_node):
    setpoints, outputs = Counter(), {topic: Counter() for topic in HYDRAULICS}

    def counter(box):
        return lambda message: box.update([Time.from_msg(message.header.stamp).nanoseconds])
    test_node.create_subscription(JointTrajectory, '/excavator/joint_setpoints',
                                  counter(setpoints), QoSProfile(depth=DEPTH))
    for topic, box in outputs.items():
        test_node.create_subscription(HydraulicState, topic, counter(box),
                                      QoSProfile(depth=DEPTH))
    dynamics = launch('excavator_dynamics', 'dynamics_node')
    hydraulics = launch('excavator_hydraulics', 'hydraulics_node')
    assert wait_for(lambda: test_node.count_subscribers('/excavator/cylinders') >= 1
                    and all(test_node.count_publishers(t) >= 1 for t in HYDRAULICS), 20.0), \
        dynamics.output() + hydraulics.output()
    # Seeing a publisher here does not mean it has matched this test's reader yet (volatile
    # topics drop what they publish before that): the start delay leaves discovery time.
    trajectory = launch('excavator_trajectory', 'trajectory_node',
                        '-p', f'publish_rate_hz:={RATE_HZ}', '-p', f'cycle_time_s:={CYCLE_TIME_S}',
                        '-p', 'wait_for_subscribers:=2', '-p', 'start_delay_s:=3.0')
    expected = int(CYCLE_TIME_S * RATE_HZ) + 1
    assert trajectory.wait_for_output('dig cycle complete', 20.0), trajectory.output()
    wait_for(lambda: len(setpoints) >= expected
             and all(sum(box.values()) >= expected for box in outputs.values()), 10.0)
    # One message per topic and setpoint, each on the plan's grid of stamps (start + k / rate
    # exactly, at 1 kHz whole milliseconds), none missing.
    seen = set(setpoints).union(*outputs.values())
    start_ns = min(seen)
    plan = {start_ns + k * 1_000_000 for k in range(expected)}
    assert seen <= plan
    for box in (setpoints, *outputs.values()):
        assert set(box.values()) <= {1}
    assert set(setpoints) == plan, f'{expected - len(setpoints)} setpoints missed the test node'
    for topic, box in outputs.items():
        assert set(box) == plan, f'{topic}: {len(plan - set(box))} of {expected} stamps missed'
