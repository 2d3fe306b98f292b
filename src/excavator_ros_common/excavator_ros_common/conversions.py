"""A core's figures as rclpy message fields: what each kind of field takes without a copy loop."""

from array import array

import numpy as np


def message_fields(figures: dict) -> dict:
    """Return ``figures`` as a message's keyword arguments, by the field each one fills.

    A float array or list fills a float64[] field (as ``array('d')``, which rclpy takes without
    checking each value), a bool array or list a bool[] field (as a list), a float a float64
    field.
    """
    return {name: _field(values) for name, values in figures.items()}


def _field(values):
    if isinstance(values, float):
        return values
    if isinstance(values, list):
        return values if values and isinstance(values[0], bool) else array('d', values)
    if values.dtype == bool:
        return values.tolist()
    return array('d', np.asarray(values, dtype=float))
