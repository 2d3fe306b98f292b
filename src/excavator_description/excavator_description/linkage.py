"""Cylinder kinematics: pin-to-pin length L(theta) and dL/dtheta of each cylinder, vectorized.

Each cylinder drives one joint (``Cylinder.joint``) through its linkage kind. A ``triangle``
closes about its joint: base pin on the parent link, rod pin on the driven link. The
``bucket_four_bar`` drives its joint through a four-bar (rocker K-J on the parent link, coupler
J-B to the driven link), solved in closed form as the intersection of two circles. The
derivative comes from differentiating the loop-closure constraints, so it is exact wherever the
linkage is not at a toggle (dL/dtheta = 0 there). Sizes come from the description: any number of
joints and of cylinders per joint.
"""

from dataclasses import dataclass
import math

from excavator_description.model import Machine, MachineDescriptionError, TRIANGLE
import numpy as np

# Sign of the cross product (B - K) x (J - K) that picks the coupler joint J above the arm.
BUCKET_LINKAGE_BRANCH = 1.0


@dataclass(frozen=True)
class CylinderKinematics:
    """Pin-to-pin length (m) and its derivative (m/rad), shape (cylinders, N)."""

    length_m: np.ndarray
    dlength_dangle_m_rad: np.ndarray
    # Where the bucket four-bar cannot close (the two circles miss): NaN in both arrays above.


def _rotate(angle: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Rotate a fixed 2-vector by each angle: shape (2, N)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * point[0] - s * point[1], s * point[0] + c * point[1]])


def _perp(vector: np.ndarray) -> np.ndarray:
    """Counter-clockwise quarter turn, the derivative of a rotated vector by its angle."""
    return np.stack([-vector[1], vector[0]])


def _triangle(angle, joint_position, base_pin, rod_pin):
    """Length and derivative of a cylinder whose rod pin turns with ``angle`` about a joint."""
    rotated = _rotate(angle, rod_pin)
    chord = joint_position[:, None] + rotated - base_pin[:, None]
    perpendicular = _perp(rotated)
    length = np.sqrt(chord[0] * chord[0] + chord[1] * chord[1])
    return length, (chord[0] * perpendicular[0] + chord[1] * perpendicular[1]) / length


def joint_origin_m(machine: Machine, index: int) -> np.ndarray:
    """Joint ``index`` in its parent's frame: the boom foot O1, else the parent link's end.

    The first joint's parent frame is base-fixed with its origin at O1; link frame i has its
    origin at its proximal joint and its x axis along the link.
    """
    return np.array([0.0 if index == 0 else machine.links[index - 1].length_m, 0.0])


def four_bar_joint_index(machine: Machine) -> int:
    """Index of the joint the bucket four-bar drives (the last joint if no cylinder uses it)."""
    return next((int(k) for c, k in zip(machine.cylinders, machine.cylinder_joint_index)
                 if c.linkage != TRIANGLE), len(machine.joints) - 1)


def bucket_coupler_joint(machine: Machine, bucket_angle_rad):
    """Coupler joint J and its derivative dJ/dtheta in the parent's frame, shape (2, N) each."""
    linkage = machine.bucket_linkage
    angle = np.atleast_1d(np.asarray(bucket_angle_rad, dtype=float))
    pin_offset = _rotate(angle, linkage.bucket_pin_m)
    origin = joint_origin_m(machine, four_bar_joint_index(machine))
    bucket_pin = origin[:, None] + pin_offset
    pivot = linkage.rocker_pivot_m[:, None]
    span = bucket_pin - pivot
    distance = np.sqrt(span[0] * span[0] + span[1] * span[1])
    r_k, r_c = linkage.rocker_length_m, linkage.coupler_length_m
    along = (distance ** 2 + r_k ** 2 - r_c ** 2) / (2.0 * distance)
    with np.errstate(invalid='ignore'):
        height = np.sqrt(r_k ** 2 - along ** 2)
    unit = span / distance
    joint = pivot + unit * along + BUCKET_LINKAGE_BRANCH * _perp(unit) * height
    # Loop closure: (J-K).J' = 0 and (J-B).(J'-B') = 0, with B' = perp(B - O3).
    to_pivot = joint - pivot
    to_pin = joint - bucket_pin
    rhs = to_pin[0] * -pin_offset[1] + to_pin[1] * pin_offset[0]
    determinant = to_pivot[0] * to_pin[1] - to_pivot[1] * to_pin[0]
    with np.errstate(divide='ignore', invalid='ignore'):
        djoint = np.stack([-to_pivot[1] * rhs, to_pivot[0] * rhs]) / determinant
    return joint, djoint


def _four_bar_cylinder(machine: Machine, angle, base_pin):
    """Length and derivative of a cylinder from ``base_pin`` to the four-bar's coupler joint."""
    joint, djoint = bucket_coupler_joint(machine, angle)
    chord = joint - base_pin[:, None]
    length = np.sqrt(chord[0] * chord[0] + chord[1] * chord[1])
    return length, (chord[0] * djoint[0] + chord[1] * djoint[1]) / length


def cylinder_kinematics(machine: Machine, joint_angles_rad) -> CylinderKinematics:
    """Length and dL/dtheta of every cylinder for joint angles (joints,) or (joints, N)."""
    q = np.asarray(joint_angles_rad, dtype=float).reshape(len(machine.joints), -1)
    lengths, derivatives = [], []
    for cylinder, index in zip(machine.cylinders, machine.cylinder_joint_index):
        if cylinder.linkage == TRIANGLE:
            length, derivative = _triangle(q[index], joint_origin_m(machine, index),
                                           cylinder.base_pin_m, cylinder.rod_pin_m)
        else:
            length, derivative = _four_bar_cylinder(machine, q[index], cylinder.base_pin_m)
        lengths.append(length)
        derivatives.append(derivative)
    return CylinderKinematics(np.stack(lengths), np.stack(derivatives))


class LinkageSample:
    """:func:`cylinder_kinematics` of one sample in plain floats, for a node's per-message path.

    Built once per machine (pins and lengths as floats); the same expressions in the same
    order as the vectorized functions, so the numbers are the same.
    """

    def __init__(self, machine: Machine):
        def pair(point):
            return None if point is None else (float(point[0]), float(point[1]))
        self._cylinders = tuple(
            (int(index), cylinder.linkage == TRIANGLE, pair(joint_origin_m(machine, index)),
             pair(cylinder.base_pin_m), pair(cylinder.rod_pin_m))
            for cylinder, index in zip(machine.cylinders, machine.cylinder_joint_index))
        linkage = machine.bucket_linkage
        self._four_bar = (pair(joint_origin_m(machine, four_bar_joint_index(machine))),
                          pair(linkage.bucket_pin_m), pair(linkage.rocker_pivot_m),
                          float(linkage.rocker_length_m) ** 2,
                          float(linkage.coupler_length_m) ** 2)

    def lengths(self, joint_angles_rad) -> tuple[list, list]:
        """Return the pin-to-pin length (m) and dL/dtheta (m/rad) of each cylinder, as lists."""
        lengths, derivatives = [], []
        for index, triangle, origin, base, rod in self._cylinders:
            angle = joint_angles_rad[index]
            if triangle:
                offset_x, offset_y = _rotated(angle, rod)
                chord_x = origin[0] + offset_x - base[0]
                chord_y = origin[1] + offset_y - base[1]
                rate_x, rate_y = -offset_y, offset_x
            else:
                (joint_x, joint_y), (rate_x, rate_y) = self._coupler_joint(angle)
                chord_x, chord_y = joint_x - base[0], joint_y - base[1]
            length = math.sqrt(chord_x * chord_x + chord_y * chord_y)
            lengths.append(length)
            derivatives.append(_ratio(chord_x * rate_x + chord_y * rate_y, length))
        return lengths, derivatives

    def _coupler_joint(self, angle):
        """:func:`bucket_coupler_joint` of one angle: J and dJ/dtheta as pairs."""
        origin, pin, pivot, rocker_squared, coupler_squared = self._four_bar
        offset = _rotated(angle, pin)
        pin_x, pin_y = origin[0] + offset[0], origin[1] + offset[1]
        span_x, span_y = pin_x - pivot[0], pin_y - pivot[1]
        distance = math.sqrt(span_x * span_x + span_y * span_y)
        along = _ratio(distance * distance + rocker_squared - coupler_squared, 2.0 * distance)
        square = rocker_squared - along * along
        height = math.sqrt(square) if square >= 0.0 else math.nan
        unit_x, unit_y = _ratio(span_x, distance), _ratio(span_y, distance)
        joint_x = pivot[0] + unit_x * along + BUCKET_LINKAGE_BRANCH * -unit_y * height
        joint_y = pivot[1] + unit_y * along + BUCKET_LINKAGE_BRANCH * unit_x * height
        pivot_x, pivot_y = joint_x - pivot[0], joint_y - pivot[1]
        to_pin_x, to_pin_y = joint_x - pin_x, joint_y - pin_y
        rhs = to_pin_x * -offset[1] + to_pin_y * offset[0]
        determinant = pivot_x * to_pin_y - pivot_y * to_pin_x
        return (joint_x, joint_y), (_ratio(-pivot_y * rhs, determinant),
                                    _ratio(pivot_x * rhs, determinant))


def _rotated(angle: float, point) -> tuple:
    """:func:`_rotate` of one angle, in floats."""
    c, s = math.cos(angle), math.sin(angle)
    return (c * point[0] - s * point[1], s * point[0] + c * point[1])


def _ratio(numerator: float, denominator: float) -> float:
    """Return numerator / denominator, NaN for a zero denominator (a linkage that is open)."""
    return numerator / denominator if denominator else math.nan


def joint_range_samples(machine: Machine, count: int = 201) -> np.ndarray:
    """Joint angles sweeping each joint over its limits, shape (joints, count)."""
    return np.linspace(machine.joint_lower_limit_rad, machine.joint_upper_limit_rad, count).T


def check_joint_limits_within_strokes(machine: Machine) -> None:
    """Refuse a description whose joint range needs a cylinder outside its stroke."""
    kinematics = cylinder_kinematics(machine, joint_range_samples(machine))
    for index, cylinder in enumerate(machine.cylinders):
        length = kinematics.length_m[index]
        derivative = kinematics.dlength_dangle_m_rad[index]
        field = f'cylinders.{cylinder.name}'
        if not np.all(np.isfinite(length)):
            raise MachineDescriptionError(
                f'{field}: the linkage cannot close over the {cylinder.joint} joint limits')
        if length.min() < cylinder.retracted_length_m - 1e-9:
            raise MachineDescriptionError(
                f'{field}.retracted_length_m: the {cylinder.joint} joint limits need '
                f'{length.min():.4f} m, shorter than the retracted '
                f'{cylinder.retracted_length_m} m')
        if length.max() > cylinder.extended_length_m + 1e-9:
            raise MachineDescriptionError(
                f'{field}.stroke_m: the {cylinder.joint} joint limits need {length.max():.4f} m, '
                f'longer than the extended {cylinder.extended_length_m:.4f} m')
        if np.any(np.sign(derivative) != np.sign(derivative[0])) or np.any(derivative == 0.0):
            raise MachineDescriptionError(
                f'{field}: dL/dtheta changes sign inside the {cylinder.joint} joint limits '
                '(a toggle position: the cylinder could not drive the joint through it)')
