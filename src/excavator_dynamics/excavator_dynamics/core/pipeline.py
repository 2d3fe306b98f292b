"""The dynamics chain of one setpoint stream: soil force and payload, joint torques, cylinders.

One object serves the node (``step``: one setpoint at a time, the soil's retained volume carried
between calls) and offline tools (``evaluate``: a whole cut at once, vectorized). ``step`` runs
each core's one-sample path in plain floats, the same expressions in the same order, so the
node's numbers equal the offline ones stamp by stamp (the tests hold them to 1e-12).
"""

from dataclasses import dataclass
import struct

from excavator_description.model import Machine
from excavator_dynamics.core.cylinders import cylinder_states, CylinderSample, CylinderStates
from excavator_dynamics.core.inverse_dynamics import InverseDynamics
from excavator_dynamics.core.soil import (
    SAMPLE_PAYLOAD_INERTIA, SAMPLE_PAYLOAD_MASS, SAMPLE_ROWS, SAMPLE_TIP_FORCE, soil_forces,
    SoilCutter, SoilForce)
import numpy as np


@dataclass(frozen=True)
class DynamicsResult:
    """Torques (3, N) the actuators supply, the soil's force and payload, cylinder states."""

    joint_torque_n_m: np.ndarray
    soil: SoilForce
    cylinders: CylinderStates


class DynamicsChain:
    """Setpoints -> soil force -> bond-graph torques -> cylinder lengths, speeds and forces.

    With ``reuse_result`` every :meth:`step` returns the same DynamicsResult, its arrays
    overwritten (Pinocchio's Data idiom): for a node that publishes each result before the
    next setpoint, a third cheaper. By default each step's result is its own.
    """

    def __init__(self, machine: Machine, reuse_result: bool = False):
        self.machine = machine
        self._dynamics = InverseDynamics(machine)
        self._cutter = SoilCutter(machine)
        self._cylinders = CylinderSample(machine)
        self._buffers = _ResultBuffers(machine) if reuse_result else None

    def reset(self) -> None:
        """Start a new cut: the bucket is empty again."""
        self._cutter.reset()

    def evaluate(self, q_rad, qd_rad_s, qdd_rad_s2) -> DynamicsResult:
        """Whole cut, arrays (joints, N), the bucket empty at the first sample."""
        q, qd, qdd = (np.asarray(a, dtype=float).reshape(len(self.machine.joints), -1)
                      for a in (q_rad, qd_rad_s, qdd_rad_s2))
        soil = soil_forces(self.machine, q, qd)
        torque = self._dynamics.torques_n_m(q, qd, qdd, soil.tip_force_n, soil.payload_mass_kg,
                                            soil.payload_inertia_kg_m2)
        return DynamicsResult(torque, soil, cylinder_states(self.machine, q, qd, torque))

    def step(self, q_rad, qd_rad_s, qdd_rad_s2) -> DynamicsResult:
        """One setpoint (3,), continuing the current cut: the cores' one-sample paths in floats.

        The same numbers as :meth:`evaluate` (the tests hold them to 1e-12), in tens of
        microseconds instead of hundreds: no array until the result is assembled.
        """
        q, qd, qdd = [*map(float, q_rad)], [*map(float, qd_rad_s)], [*map(float, qdd_rad_s2)]
        soil, beyond_blade = self._cutter.sample(q, qd)
        torque = self._dynamics.torque_floats(q, qd, qdd, soil[SAMPLE_TIP_FORCE],
                                              soil[SAMPLE_PAYLOAD_MASS],
                                              soil[SAMPLE_PAYLOAD_INERTIA])
        values, flags = self._cylinders.values(q, qd, torque)
        if self._buffers is not None:
            return self._buffers.filled(torque, soil, beyond_blade, values, flags)
        return DynamicsResult(np.array(torque)[:, None], SoilForce.of_sample(soil, beyond_blade),
                              CylinderSample.of_arrays(np.array(values), np.array(flags)))


class _ResultBuffers:
    """One DynamicsResult whose arrays are refilled by each step (``reuse_result``).

    Its arrays are views of one float and one flag buffer, each written by one ``struct`` call
    (cheaper than numpy's conversion of a list).
    """

    def __init__(self, machine: Machine):
        joints, cylinders = len(machine.joints), len(machine.cylinders)
        numbers = np.zeros(joints + SAMPLE_ROWS + 3 * cylinders)
        flags = np.zeros(1 + 2 * cylinders, dtype=bool)
        self._numbers, self._flags = memoryview(numbers).cast('B'), memoryview(flags).cast('B')
        self._number_packer = struct.Struct(f'={numbers.size}d')
        self._flag_packer = struct.Struct(f'={flags.size}?')
        self.result = DynamicsResult(
            numbers[:joints, None],
            SoilForce.of_arrays(numbers[joints:joints + SAMPLE_ROWS], flags[:1]),
            CylinderSample.of_arrays(numbers[joints + SAMPLE_ROWS:], flags[1:]))

    def filled(self, torque, soil, beyond_blade, values, flags) -> DynamicsResult:
        """Return the result, its arrays holding this step's floats."""
        self._number_packer.pack_into(self._numbers, 0, *torque, *soil, *values)
        self._flag_packer.pack_into(self._flags, 0, beyond_blade, *flags)
        return self.result
