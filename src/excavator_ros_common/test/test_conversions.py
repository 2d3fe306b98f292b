"""Core figures fill rclpy message fields of each kind, values unchanged."""

from array import array

from excavator_msgs.msg import HydraulicState
from excavator_ros_common.conversions import message_fields
import numpy as np


def test_float_and_bool_arrays_and_floats_fill_their_fields_unchanged():
    figures = {'fed_chamber_pressure_pa': np.array([1.5e6, -2.0e3, np.nextafter(0.0, 1.0)]),
               'cavitating': np.array([True, False, True]), 'engine_power_w': 1.25e4}
    fields = message_fields(figures)
    assert isinstance(fields['fed_chamber_pressure_pa'], array)
    message = HydraulicState(**fields)
    assert message.fed_chamber_pressure_pa.tolist() == figures['fed_chamber_pressure_pa'].tolist()
    assert message.cavitating == [True, False, True]
    assert message.engine_power_w == 1.25e4
