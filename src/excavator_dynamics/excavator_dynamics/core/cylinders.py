"""From joint torques and rates to cylinder lengths, piston speeds and forces (SCIENCE.md s. 4).

Virtual work on each joint: the forces F_i of the cylinders driving joint j do the work of its
torque, sum_i F_i dL_i = tau_j d theta_j, and each piston speed is x_dot_i = (dL_i/dtheta_j)
theta_dot_j; hence sum_i F_i x_dot_i = tau_j theta_dot_j per joint. One cylinder on a joint
takes F = tau / (dL/dtheta) (positive pushing, i.e. extending). Several cylinders on one joint
share its torque at equal pressure (see :func:`cylinder_forces_n`).
Samples whose length lies outside the stroke, or where dL/dtheta (nearly) vanishes or the bucket
four-bar cannot close, are flagged per sample rather than refused, so that a node can report
them on /diagnostics and go on; :func:`check_sample` raises for a single sample instead.
"""

from dataclasses import dataclass
import math

from excavator_description.linkage import cylinder_kinematics, LinkageSample
from excavator_description.model import Machine
import numpy as np

# Below this |dL/dtheta| (m/rad) the cylinder cannot drive its joint: 1 kN m would need > 1 MN.
SINGULAR_DERIVATIVE_M_RAD = 1e-3
# Lengths this close outside the stroke are rounding, not a stroke violation.
STROKE_TOLERANCE_M = 1e-9


class CylinderLimitError(ValueError):
    """A setpoint the cylinders cannot follow; the message names each cylinder and why."""


@dataclass(frozen=True)
class CylinderStates:
    """Per cylinder (in ``Machine.cylinders`` order) by sample, shape (cylinders, N).

    ``force_n`` is NaN where ``singular`` (the force is unbounded or the linkage is open).
    """

    length_m: np.ndarray
    velocity_m_s: np.ndarray
    force_n: np.ndarray
    within_stroke: np.ndarray
    singular: np.ndarray


def cylinder_forces_n(machine: Machine, joint_torques_n_m, dlength_dangle_m_rad) -> np.ndarray:
    """Cylinder forces (cylinders, N) doing the virtual work of the joint torques (joints, N).

    The cylinders on one joint are fed in parallel by its valve, so their pressurised chambers
    (the cap when pushing, the annulus when pulling) hold one pressure p_j and each force is
    in proportion to its pressurised area: F_i = p_j A_i sign(dL_i/dtheta). Virtual work,
    sum_i F_i dL_i/dtheta = tau_j, then gives p_j = tau_j / sum_i A_i |dL_i/dtheta|.
    """
    joint = machine.cylinder_joint_index
    on_joint = joint[:, None] == np.arange(len(machine.joints))[:, None, None]  # (joints, cyl., 1)
    torque = np.asarray(joint_torques_n_m, dtype=float)[joint]
    derivative = np.asarray(dlength_dangle_m_rad, dtype=float)
    cap = np.array([c.cap_area_m2 for c in machine.cylinders])[:, None]
    annulus = np.array([c.annulus_area_m2 for c in machine.cylinders])[:, None]
    area = np.where(torque * derivative >= 0.0, cap, annulus)
    with np.errstate(divide='ignore', invalid='ignore'):
        pressure = torque / np.where(on_joint, area * np.abs(derivative), 0.0).sum(axis=1)[joint]
        return pressure * area * np.sign(derivative)


def cylinder_states(machine: Machine, joint_angles_rad, joint_rates_rad_s,
                    joint_torques_n_m) -> CylinderStates:
    """Map joint angles, rates and torques, (joints,) or (joints, N), to cylinder states."""
    q, qd, torque = (np.asarray(a, dtype=float).reshape(len(machine.joints), -1)
                     for a in (joint_angles_rad, joint_rates_rad_s, joint_torques_n_m))
    kinematics = cylinder_kinematics(machine, q)
    length, derivative = kinematics.length_m, kinematics.dlength_dangle_m_rad
    singular = ~(np.abs(derivative) >= SINGULAR_DERIVATIVE_M_RAD)
    retracted = np.array([c.retracted_length_m for c in machine.cylinders])[:, None]
    extended = np.array([c.extended_length_m for c in machine.cylinders])[:, None]
    within = ((length >= retracted - STROKE_TOLERANCE_M)
              & (length <= extended + STROKE_TOLERANCE_M))
    force = np.where(singular, np.nan, cylinder_forces_n(machine, torque, derivative))
    return CylinderStates(length, derivative * qd[machine.cylinder_joint_index], force, within,
                          singular)


class CylinderSample:
    """:func:`cylinder_states` of one sample in plain floats: the node's per-message path.

    Built once per machine; the same rules in the same order, so the numbers are the same.
    """

    def __init__(self, machine: Machine):
        self._linkage = LinkageSample(machine)
        self._cylinders = tuple(
            (int(k), c.cap_area_m2, c.annulus_area_m2, c.retracted_length_m - STROKE_TOLERANCE_M,
             c.extended_length_m + STROKE_TOLERANCE_M)
            for c, k in zip(machine.cylinders, machine.cylinder_joint_index))
        self._joints = len(machine.joints)

    def states(self, joint_angles_rad, joint_rates_rad_s, joint_torques_n_m) -> CylinderStates:
        """Return the CylinderStates (arrays (cylinders, 1)) of one setpoint's floats."""
        values, flags = self.values(joint_angles_rad, joint_rates_rad_s, joint_torques_n_m)
        return self.of_arrays(np.array(values), np.array(flags))

    @staticmethod
    def of_arrays(values: np.ndarray, flags: np.ndarray) -> CylinderStates:
        """Return the CylinderStates whose arrays are views of :meth:`values`' as arrays."""
        length, speed, force = values.reshape(3, -1, 1)
        flags = flags.reshape(-1, 2, 1)
        return CylinderStates(length, speed, force, flags[:, 0], flags[:, 1])

    def values(self, joint_angles_rad, joint_rates_rad_s, joint_torques_n_m) -> tuple:
        """Return the states as floats: lengths, speeds, forces; flags within, singular each."""
        lengths, derivatives = self._linkage.lengths(joint_angles_rad)
        # cylinder_forces_n: the cylinders on one joint share its pressure.
        loads, areas = [0.0] * self._joints, []
        for (k, cap, annulus, _, _), derivative in zip(self._cylinders, derivatives):
            area = cap if joint_torques_n_m[k] * derivative >= 0.0 else annulus
            areas.append(area)
            loads[k] += area * abs(derivative)
        speeds, forces, flags = [], [], []
        for (k, _, _, low, high), area, length, derivative in zip(
                self._cylinders, areas, lengths, derivatives):
            singular = not abs(derivative) >= SINGULAR_DERIVATIVE_M_RAD
            speeds.append(derivative * joint_rates_rad_s[k])
            # Times sign(dL/dtheta), +-1 where not singular: exactly a negation or nothing.
            force = joint_torques_n_m[k] / loads[k] * area if not singular else math.nan
            forces.append(-force if derivative < 0.0 else force)
            flags += (low <= length <= high, singular)
        return lengths + speeds + forces, flags


def publishable(states: CylinderStates) -> np.ndarray:
    """Per sample (N,): True where every cylinder's state is a finite number worth publishing."""
    return ~states.singular.any(axis=0) & np.all(
        [np.isfinite(a).all(axis=0) for a in (states.length_m, states.velocity_m_s,
                                              states.force_n)], axis=0)


def sample_publishable(states: CylinderStates, index: int = 0) -> bool:
    """:func:`publishable` of sample ``index`` alone (see :func:`values_publishable`)."""
    values, flags = _sample_floats(states, index)
    return values_publishable(values, flags)


def values_publishable(values: list, flags: list) -> bool:
    """:func:`publishable` of one sample's :meth:`CylinderSample.values`, in floats."""
    return not any(flags[1::2]) and all(map(math.isfinite, values))


def sample_problems(machine: Machine, states: CylinderStates, index: int = 0) -> list[str]:
    """Return one message per cylinder that cannot follow sample ``index`` (empty when fine)."""
    return values_problems(machine, *_sample_floats(states, index))


def values_problems(machine: Machine, values: list, flags: list) -> list[str]:
    """:func:`sample_problems` of one sample's :meth:`CylinderSample.values` (the node's)."""
    problems = []
    for cylinder, length, within, singular in zip(machine.cylinders, values, flags[0::2],
                                                  flags[1::2]):
        if singular:
            problems.append(f'{cylinder.name}: singular linkage (dL/dtheta ~ 0 or the '
                            'four-bar cannot close), force unbounded')
        if not within:
            problems.append(
                f'{cylinder.name}: length {length:.4f} m outside the stroke '
                f'[{cylinder.retracted_length_m}, {cylinder.extended_length_m:.4f}] m')
    return problems


def _sample_floats(states: CylinderStates, index: int) -> tuple:
    """Return sample ``index`` of ``states`` laid out as :meth:`CylinderSample.values`."""
    values = (states.length_m[:, index].tolist() + states.velocity_m_s[:, index].tolist()
              + states.force_n[:, index].tolist())
    flags = np.stack([states.within_stroke[:, index], states.singular[:, index]], axis=1)
    return values, flags.ravel().tolist()


def check_sample(machine: Machine, states: CylinderStates, index: int = 0) -> None:
    """Raise :class:`CylinderLimitError` if sample ``index`` is outside a stroke or singular."""
    problems = sample_problems(machine, states, index)
    if problems:
        raise CylinderLimitError('; '.join(problems))
