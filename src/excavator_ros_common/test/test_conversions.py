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


def test_float_and_bool_lists_fill_their_fields_as_the_arrays_do():
    as_arrays = {'fed_chamber_pressure_pa': np.array([1.5e6, -2.0e3, 5e-324]),
                 'cavitating': np.array([False, True, False])}
    as_lists = {name: values.tolist() for name, values in as_arrays.items()}
    from_lists, from_arrays = (HydraulicState(**message_fields(figures))
                               for figures in (as_lists, as_arrays))
    assert isinstance(message_fields(as_lists)['fed_chamber_pressure_pa'], array)
    assert from_lists == from_arrays
    assert from_lists.cavitating == [False, True, False]
