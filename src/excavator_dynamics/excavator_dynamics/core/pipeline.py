"""The dynamics chain of one setpoint stream: soil force and payload, joint torques, cylinders.

One object serves the node (``step``: one setpoint at a time, the soil's retained volume carried
between calls) and offline tools (``evaluate``: a whole cut at once, vectorized). ``step`` runs
each core's one-sample path in plain floats, the same expressions in the same order, so the
node's numbers equal the offline ones stamp by stamp (the tests hold them to 1e-12).
"""

from dataclasses import dataclass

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
        q, qd, qdd = ([float(v) for v in a] for a in (q_rad, qd_rad_s, qdd_rad_s2))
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
    """One DynamicsResult whose arrays are refilled by each step (``reuse_result``)."""

    def __init__(self, machine: Machine):
        cylinders = len(machine.cylinders)
        self._torque = np.zeros((len(machine.joints), 1))
        self._soil = np.zeros(SAMPLE_ROWS)
        self._beyond_blade = np.zeros(1, dtype=bool)
        self._values = np.zeros(3 * cylinders)
        self._flags = np.zeros(2 * cylinders, dtype=bool)
        self.result = DynamicsResult(
            self._torque, SoilForce.of_arrays(self._soil, self._beyond_blade),
            CylinderSample.of_arrays(self._values, self._flags))

    def filled(self, torque, soil, beyond_blade, values, flags) -> DynamicsResult:
        """Return the result, its arrays holding this step's floats."""
        self._torque[:, 0] = torque
        self._soil[:] = soil
        self._beyond_blade[0] = beyond_blade
        self._values[:] = values
        self._flags[:] = flags
        return self.result
