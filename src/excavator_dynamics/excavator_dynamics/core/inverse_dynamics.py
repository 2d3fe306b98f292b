"""Joint torques from the generated bond-graph equations: the runtime side, without sympy.

Deriving the equations needs sympy (:mod:`.excavator_model`); evaluating them needs only the
committed :mod:`.excavator_equations`, so a node that imports this module starts quickly.
"""

from excavator_dynamics.core import excavator_equations
import numpy as np


def machine_parameters(machine) -> tuple:
    """Return the machine's numbers in the order of excavator_model.PARAMETERS."""
    links = machine.links
    return (tuple(float(v) for v in machine.boom_foot_offset_m)
            + tuple(link.length_m for link in links) + tuple(link.mass_kg for link in links)
            + tuple(link.inertia_kg_m2 for link in links)
            + tuple(link.centroid_distance_m for link in links)
            + tuple(link.centroid_angle_rad for link in links) + (machine.gravity_m_s2,))


_BUCKET_MASS = excavator_equations.PARAMETERS.index('M4')
_BUCKET_INERTIA = excavator_equations.PARAMETERS.index('J4')


def with_payload(parameters: tuple, payload_mass_kg, payload_inertia_kg_m2) -> tuple:
    """Return the parameters with a payload (scalars or (N,)) added to the bucket.

    The payload's centroid is the bucket's own G4 (docs/soil_model.md), so bucket and payload
    are one body of summed mass and summed centroidal inertia; the generated equations take
    per-sample parameters elementwise.
    """
    values = list(parameters)
    values[_BUCKET_MASS] = values[_BUCKET_MASS] + payload_mass_kg
    values[_BUCKET_INERTIA] = values[_BUCKET_INERTIA] + payload_inertia_kg_m2
    return tuple(values)


def _as_samples(values, rows: int, label: str) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim not in (1, 2) or array.shape[0] != rows:
        raise ValueError(f'{label}: expected shape ({rows},) or ({rows}, N), got {array.shape}')
    return array.reshape(rows, -1)


class InverseDynamics:
    """Joint torques of a Machine from the generated bond-graph equations (no derivation)."""

    def __init__(self, machine):
        self._equations = excavator_equations
        self.parameters = machine_parameters(machine)
        self._zero_tip = (0.0, 0.0)

    def torques_n_m(self, q_rad, qd_rad_s, qdd_rad_s2, tip_force_n=None, payload_mass_kg=0.0,
                    payload_inertia_kg_m2=0.0) -> np.ndarray:
        """Return torques (3, N) the actuators supply; ``tip_force_n``: soil ON bucket (2, N).

        The payload in the bucket (mass and centroidal inertia, scalars or (N,)) sits at G4.
        """
        q = _as_samples(q_rad, 3, 'q_rad')
        qd = _as_samples(qd_rad_s, 3, 'qd_rad_s')
        qdd = _as_samples(qdd_rad_s2, 3, 'qdd_rad_s2')
        samples = max(q.shape[1], qd.shape[1], qdd.shape[1])
        tip = (np.zeros((2, 1)) if tip_force_n is None
               else _as_samples(tip_force_n, 2, 'tip_force_n'))
        q, qd, qdd, tip = (np.broadcast_to(a, (a.shape[0], samples)) for a in (q, qd, qdd, tip))
        parameters = with_payload(self.parameters, payload_mass_kg, payload_inertia_kg_m2)
        return self._equations.torques(q, qd, qdd, tip, parameters)

    def payload_torques_n_m(self, q_rad, qd_rad_s, qdd_rad_s2, payload_mass_kg,
                            payload_inertia_kg_m2) -> np.ndarray:
        """Return the payload's part (3, N) of the torques: with it minus without it.

        The torques are affine in the bucket's mass and inertia at a fixed centroid, so this is
        the payload's own weight and inertia as every joint carries it (the report's share).
        """
        return (self.torques_n_m(q_rad, qd_rad_s, qdd_rad_s2, None, payload_mass_kg,
                                 payload_inertia_kg_m2)
                - self.torques_n_m(q_rad, qd_rad_s, qdd_rad_s2))

    def torque_sample(self, q, qd, qdd, tip_force=None, payload_mass_kg=0.0,
                      payload_inertia_kg_m2=0.0) -> np.ndarray:
        """Return the torques (3,) of one sample as an array (see :meth:`torque_floats`)."""
        return np.array(self.torque_floats(q, qd, qdd, tip_force, payload_mass_kg,
                                           payload_inertia_kg_m2))

    def torque_floats(self, q, qd, qdd, tip_force=None, payload_mass_kg=0.0,
                      payload_inertia_kg_m2=0.0) -> list:
        """Return the torques of one sample as a list of floats: the node's path, no array."""
        tip = self._zero_tip if tip_force is None else tip_force
        parameters = with_payload(self.parameters, payload_mass_kg, payload_inertia_kg_m2)
        return self._equations.torque_sample(q, qd, qdd, tip, parameters)

    def moduli(self, q_rad) -> np.ndarray:
        """Return the MTF moduli r1..r18 (18, N) (Jacobian entries, see planar_chain_graph)."""
        return self._equations.moduli(_as_samples(q_rad, 3, 'q_rad'), self.parameters)
