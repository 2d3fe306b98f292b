"""The one limit rule every node and tool applies, and reasons bounded whatever the input."""

import math

from excavator_description.input_checks import (
    bounded_reason, check_finite_results, check_within, InputRejected, joint_order, listed,
    MAX_REASON_CHARS, ordered_arrays, ordered_floats)
import numpy as np
import pytest

NAMES = ['boom', 'arm', 'bucket']
LOWER, UPPER = [-1.0, -2.0, -3.0], [1.0, 2.0, 3.0]


def test_values_on_the_bounds_are_within():
    check_within('positions', LOWER, LOWER, UPPER, NAMES)
    check_within('positions', UPPER, LOWER, UPPER, NAMES)


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf, math.nextafter(2.0, 3.0)])
def test_a_value_not_within_its_bounds_is_refused_naming_key_and_joint(bad):
    with pytest.raises(InputRejected, match=r'^start_position_rad: arm '):
        check_within('start_position_rad', [0.0, bad, 0.0], LOWER, UPPER, NAMES)


def test_scalar_bounds_apply_to_every_joint():
    check_within('velocities', [-10.0, 0.0, 10.0], -10.0, 10.0, NAMES)
    with pytest.raises(InputRejected, match='bucket'):
        check_within('velocities', [0.0, 0.0, 10.5], -10.0, 10.0, NAMES)


def test_a_hundred_thousand_unknown_names_give_a_short_reason_with_their_count():
    names = [f'joint_{k}' for k in range(100_000)]
    with pytest.raises(InputRejected) as refusal:
        joint_order(names, NAMES)
    reason = str(refusal.value)
    assert len(reason) <= MAX_REASON_CHARS, len(reason)
    assert "'joint_0'" in reason and 'and 99995 more' in reason


def test_duplicated_names_are_listed_with_their_count():
    with pytest.raises(InputRejected) as refusal:
        joint_order(['boom'] * 50_000, NAMES)
    assert len(str(refusal.value)) <= MAX_REASON_CHARS and 'and 49995 more' in str(refusal.value)


def test_a_long_reason_is_cut_and_says_its_length():
    cut = bounded_reason('x' * 10_000)
    assert len(cut) == MAX_REASON_CHARS and cut.endswith('... (10000 characters)')
    assert bounded_reason('short') == 'short'


def test_a_short_list_is_listed_whole():
    assert listed(['a', 'b']) == "['a', 'b']"
    assert listed(range(7)) == '[0, 1, 2, 3, 4] and 2 more'


@pytest.mark.parametrize('bad', [[1.0, math.nan], math.inf, np.full((3, 1), -math.inf),
                                 np.append(np.ones(999), math.nan)])
def test_a_non_finite_result_is_refused_whether_array_list_or_number(bad):
    check_finite_results({'fine': [1.0, -2.0], 'flags': [True, False], 'total': 3.0,
                          'sample': np.ones((3, 1)), 'cycle': np.ones(1000)})
    with pytest.raises(InputRejected, match='^bad: non-finite result'):
        check_finite_results({'fine': 1.0, 'bad': bad})


def test_ordered_floats_reorders_by_name_and_refuses_as_the_arrays_do():
    reordered = ordered_floats(NAMES[::-1], NAMES, {'effort': [3, 2.0, np.float64(1.0)]})
    assert reordered == {'effort': [1.0, 2.0, 3.0]}
    assert ordered_floats(NAMES, NAMES, {'velocity': []}, optional=('velocity',)) == {
        'velocity': None}
    for values, reason in (([1.0, 2.0], 'expected 3 values, got 2'),
                           ([1.0, math.nan, 3.0], 'non-finite value'),
                           ([1.0, 'x', 3.0], 'expected 3 numbers')):
        with pytest.raises(InputRejected, match=f'^effort: {reason}'):
            ordered_floats(NAMES, NAMES, {'effort': values})
        with pytest.raises(InputRejected, match=f'^effort: {reason}'):
            ordered_arrays(NAMES, NAMES, {'effort': values})
