"""The trajectory parameters' rule: a bad mode, count or position is refused by its name."""

import math

from excavator_description import load_machine
from excavator_trajectory.core.quintic import (
    checked_dig_cycle, Mode, REFERENCE_DIG_GOAL_RAD, REFERENCE_DIG_START_RAD,
    TrajectoryParameterError)
import pytest

MACHINE = load_machine()


def test_the_reference_dig_is_taken_with_its_mode():
    cycle = checked_dig_cycle(MACHINE, REFERENCE_DIG_START_RAD, REFERENCE_DIG_GOAL_RAD, 2.0,
                              'repeat')
    assert cycle.mode is Mode.REPEAT


@pytest.mark.parametrize('start, goal, mode, words', [
    (REFERENCE_DIG_START_RAD, REFERENCE_DIG_GOAL_RAD, 'twice', "mode: 'twice' is not one of"),
    (REFERENCE_DIG_START_RAD[:2], REFERENCE_DIG_GOAL_RAD, 'once',
     'start_position_rad: expected 3 values, got 2'),
    (REFERENCE_DIG_START_RAD, None, 'once', 'goal_position_rad: expected 3 values, got 0'),
    (REFERENCE_DIG_START_RAD, [REFERENCE_DIG_GOAL_RAD[0] + 2 * math.pi,
                               *REFERENCE_DIG_GOAL_RAD[1:]], 'once', 'goal_position_rad'),
])
def test_a_bad_parameter_is_refused_by_name(start, goal, mode, words):
    with pytest.raises(TrajectoryParameterError) as refused:
        checked_dig_cycle(MACHINE, list(start) if start is not None else None, goal, 2.0, mode)
    assert words in str(refused.value)
