"""The excavator's bond-graph inverse dynamics against independent truths.

Newton-Euler (a second formulation), energy conservation along the quintic cycle, and a
finite-difference Jacobian of centroid positions computed here from SCIENCE.md section 1.
"""

from excavator_description import load_machine
from excavator_dynamics.core import excavator_model
from excavator_dynamics.core.inverse_dynamics import InverseDynamics
from excavator_dynamics.core.newton_euler import newton_euler_torques
from excavator_dynamics.core.pipeline import DynamicsChain
from excavator_trajectory.core.quintic import (
    DigCycle, Mode, REFERENCE_DIG_GOAL_RAD, REFERENCE_DIG_START_RAD, rest_to_rest)
import numpy as np
import pytest

MACHINE = load_machine()
HEAVY_BUCKET = load_machine(overrides={'links.bucket.mass_kg': 80.0,
                                       'links.bucket.centroid_angle_rad': -0.4,
                                       'base.boom_foot_offset_m': [0.3, 0.9]})


def points(machine, q):
    """Return G2, G3, G4 and O4 (each (2, N)) from the written-out convention of SCIENCE.md."""
    q = np.asarray(q, dtype=float).reshape(3, -1)
    theta = np.cumsum(q, axis=0)
    joint = np.asarray(machine.boom_foot_offset_m, dtype=float)[:, None]
    centroids = []
    for link, angle in zip(machine.links, theta):
        joint = joint + link.length_m * np.array([np.cos(angle), np.sin(angle)])
        offset = angle - link.centroid_angle_rad
        centroids.append(joint - link.centroid_distance_m * np.array([np.cos(offset),
                                                                      np.sin(offset)]))
    return centroids + [joint]


def finite_difference_jacobians(machine, q, step=1e-6):
    """Return d(point)/dq (4 points, 2, 3) by central differences at one configuration."""
    jacobian = np.zeros((4, 2, 3))
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = step
        ahead, behind = points(machine, q + dq), points(machine, q - dq)
        for k in range(4):
            jacobian[k, :, j] = (ahead[k] - behind[k])[:, 0] / (2 * step)
    return jacobian


def random_states(count, seed):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (3, count)), rng.uniform(-2.0, 2.0, (3, count)),
            rng.uniform(-6.0, 6.0, (3, count)), rng.uniform(-8e3, 8e3, (2, count)))


@pytest.mark.parametrize('machine', [MACHINE, HEAVY_BUCKET], ids=['reference', 'overridden'])
@pytest.mark.parametrize('with_tip_force', [False, True])
def test_bond_graph_agrees_with_newton_euler_to_1e_9(machine, with_tip_force):
    q, qd, qdd, tip = random_states(400, seed=3)
    tip = tip if with_tip_force else None
    bond_graph = InverseDynamics(machine).torques_n_m(q, qd, qdd, tip)
    newton_euler = newton_euler_torques(machine, q, qd, qdd, tip)
    scale = np.maximum(np.abs(newton_euler), 1.0)
    assert np.max(np.abs(bond_graph - newton_euler) / scale) < 1e-9


def test_single_sample_path_equals_the_vectorized_path():
    q, qd, qdd, tip = random_states(20, seed=4)
    dynamics = InverseDynamics(MACHINE)
    vectorized = dynamics.torques_n_m(q, qd, qdd, tip)
    for n in range(q.shape[1]):
        sample = dynamics.torque_sample(q[:, n], qd[:, n], qdd[:, n], tip[:, n])
        np.testing.assert_allclose(sample, vectorized[:, n], rtol=1e-13, atol=1e-9)
    np.testing.assert_allclose(dynamics.torque_sample(q[:, 0], qd[:, 0], qdd[:, 0]),
                               dynamics.torques_n_m(q[:, 0], qd[:, 0], qdd[:, 0])[:, 0])


def test_tip_force_enters_as_minus_the_tip_jacobian_transpose():
    q, qd, qdd, tip = random_states(30, seed=5)
    dynamics = InverseDynamics(MACHINE)
    difference = dynamics.torques_n_m(q, qd, qdd, tip) - dynamics.torques_n_m(q, qd, qdd)
    jacobian = np.stack([finite_difference_jacobians(MACHINE, q[:, n])[3]
                         for n in range(q.shape[1])], axis=-1)
    np.testing.assert_allclose(difference, -np.einsum('ijn,in->jn', jacobian, tip),
                               rtol=1e-6, atol=1e-4)


@pytest.mark.parametrize('machine', [MACHINE, HEAVY_BUCKET], ids=['reference', 'overridden'])
def test_bond_graph_with_a_per_sample_payload_agrees_with_newton_euler_to_1e_9(machine):
    q, qd, qdd, tip = random_states(400, seed=11)
    rng = np.random.default_rng(12)
    mass, inertia = rng.uniform(0.0, 80.0, 400), rng.uniform(0.0, 2.0, 400)
    bond_graph = InverseDynamics(machine).torques_n_m(q, qd, qdd, tip, mass, inertia)
    newton_euler = newton_euler_torques(machine, q, qd, qdd, tip, mass, inertia)
    np.testing.assert_allclose(bond_graph, newton_euler, rtol=1e-9, atol=1e-9)
    empty = InverseDynamics(machine).torques_n_m(q, qd, qdd, tip)
    assert np.abs(bond_graph - empty).max() > 100.0


@pytest.mark.parametrize('q', [[0.2, -1.0, -0.8], [-0.3, -2.0, -1.5], [0.6, -0.6, -0.2]])
def test_static_payload_torque_is_m_g_x_of_the_retained_soil_about_each_joint(q):
    """The payload sits at G4: each joint holds m g times G4's lever arm in x."""
    mass, inertia = 64.0, 1.4
    q = np.asarray(q, dtype=float)
    dynamics = InverseDynamics(MACHINE)
    rest = np.zeros(3)
    payload = dynamics.payload_torques_n_m(q, rest, rest, mass, inertia)[:, 0]
    theta = np.cumsum(q)
    joints_x = MACHINE.boom_foot_offset_m[0] + np.concatenate(
        [[0.0], np.cumsum([k.length_m * np.cos(t) for k, t in zip(MACHINE.links, theta)])])
    bucket = MACHINE.links[2]
    centroid_x = joints_x[3] - bucket.centroid_distance_m * np.cos(
        theta[2] - bucket.centroid_angle_rad)
    np.testing.assert_allclose(payload, mass * MACHINE.gravity_m_s2 * (centroid_x - joints_x[:3]),
                               rtol=1e-12, atol=1e-9)


def test_chain_step_gives_the_vectorized_numbers_with_the_payload_on_the_reference_dig():
    cycle = DigCycle(REFERENCE_DIG_START_RAD, REFERENCE_DIG_GOAL_RAD, 10.0, Mode.ONCE)
    samples = cycle.sample(cycle.sample_times(100.0))
    arrays = (samples.position_rad, samples.velocity_rad_s, samples.acceleration_rad_s2)
    chain = DynamicsChain(MACHINE)
    offline = chain.evaluate(*arrays)
    steps = [chain.step(*(a[:, n] for a in arrays)) for n in range(samples.time_s.size)]
    np.testing.assert_allclose(np.hstack([s.joint_torque_n_m for s in steps]),
                               offline.joint_torque_n_m, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(np.hstack([s.cylinders.force_n for s in steps]),
                               offline.cylinders.force_n, rtol=1e-12, atol=1e-9)
    # After the exit the torques carry the payload: Newton-Euler with it, not without.
    out = offline.soil.depth_m == 0.0
    assert offline.soil.payload_mass_kg[out].min() > 10.0
    reference = newton_euler_torques(MACHINE, *arrays, offline.soil.tip_force_n,
                                     offline.soil.payload_mass_kg,
                                     offline.soil.payload_inertia_kg_m2)
    np.testing.assert_allclose(offline.joint_torque_n_m, reference, rtol=1e-9, atol=1e-9)


def test_static_torques_hold_the_weights_by_virtual_work():
    q = np.array([0.2, -1.0, -0.8])
    torques = InverseDynamics(MACHINE).torques_n_m(q, np.zeros(3), np.zeros(3))[:, 0]
    jacobians = finite_difference_jacobians(MACHINE, q)
    weights = [link.mass_kg * MACHINE.gravity_m_s2 for link in MACHINE.links]
    expected = sum(w * jacobians[k, 1] for k, w in enumerate(weights))
    np.testing.assert_allclose(torques, expected, rtol=1e-7)


def test_moduli_match_a_finite_difference_jacobian_of_the_centroids_and_tip():
    q, _, _, _ = random_states(12, seed=6)
    moduli = InverseDynamics(MACHINE).moduli(q)
    for n in range(q.shape[1]):
        jacobian = finite_difference_jacobians(MACHINE, q[:, n])
        expected = np.concatenate([jacobian[0][:, :1].ravel(), jacobian[1][:, :2].ravel(),
                                   jacobian[2].ravel(), jacobian[3].ravel()])
        np.testing.assert_allclose(moduli[:, n], expected, rtol=1e-7, atol=1e-8)


def test_r8_is_the_papers_modulus_of_the_bucket_centroid_on_theta3():
    q, _, _, _ = random_states(50, seed=7)
    a3, a4 = MACHINE.links[1].length_m, MACHINE.links[2].length_m
    bucket = MACHINE.links[2]
    theta3, theta4 = q[0] + q[1], q[0] + q[1] + q[2]
    paper = (-a3 * np.sin(theta3) - a4 * np.sin(theta4)
             + bucket.centroid_distance_m * np.sin(theta4 - bucket.centroid_angle_rad))
    np.testing.assert_allclose(InverseDynamics(MACHINE).moduli(q)[7], paper, rtol=1e-12)


def energy_and_velocities(machine, q, qd):
    """Kinetic plus potential energy from centroid velocities, and the tip velocity."""
    step = 1e-6
    kinetic = potential = 0.0
    velocities = []
    for k in range(4):
        ahead = points(machine, q + step * qd)[k]
        behind = points(machine, q - step * qd)[k]
        velocities.append((ahead - behind) / (2 * step))
    omega = np.cumsum(qd, axis=0)
    for k, link in enumerate(machine.links):
        kinetic = kinetic + 0.5 * link.mass_kg * np.sum(velocities[k] ** 2, axis=0) \
            + 0.5 * link.inertia_kg_m2 * omega[k] ** 2
        potential = potential + link.mass_kg * machine.gravity_m_s2 * points(machine, q)[k][1]
    return kinetic + potential, velocities[3]


def test_joint_power_balances_energy_rate_and_tip_force_power_along_the_quintic_cycle():
    time = np.linspace(0.0, 10.0, 10_001)
    cycle = rest_to_rest([-0.10, -0.55, -0.50], [0.30, -2.45, -2.10], 10.0, time)
    tip = np.array([-2.0e3 * np.sin(0.5 * time), 1.5e3 * np.cos(0.3 * time)])
    torques = InverseDynamics(MACHINE).torques_n_m(cycle.position_rad, cycle.velocity_rad_s,
                                                   cycle.acceleration_rad_s2, tip)
    energy, tip_velocity = energy_and_velocities(MACHINE, cycle.position_rad,
                                                 cycle.velocity_rad_s)
    # actuators' power = rate of stored energy + power the bucket delivers to the soil (-F.v)
    joint_power = np.sum(torques * cycle.velocity_rad_s, axis=0)
    delivered = joint_power + np.sum(tip * tip_velocity, axis=0)
    dt = time[1] - time[0]
    work = np.concatenate([[0.0], np.cumsum(0.5 * (delivered[1:] + delivered[:-1]) * dt)])
    scale = np.max(np.abs(energy - energy[0]))
    assert scale > 100.0
    assert np.max(np.abs(work - (energy - energy[0]))) < 1e-5 * scale
    rate = np.gradient(energy, dt)
    assert np.max(np.abs(rate[1:-1] - delivered[1:-1])) < 1e-4 * np.max(np.abs(delivered))


def test_committed_equations_equal_a_fresh_derivation_from_the_graph():
    fresh = excavator_model.generate_module()
    assert excavator_model.GENERATED_MODULE.read_text(encoding='utf-8') == fresh


def test_graph_has_the_papers_elements_with_derivative_causality_on_every_inertia():
    graph = excavator_model.excavator_graph().graph
    kinds = [c.kind for c in graph.components.values()]
    assert sorted(c.name for c in graph.components.values() if c.kind == 'MTF') == \
        sorted(f'r{i}' for i in range(1, 19))
    assert (kinds.count('I'), kinds.count('Se'), kinds.count('MSe'), kinds.count('Sf')) == \
        (9, 3, 2, 3)
    for component in graph.components.values():
        if component.kind == 'I':
            assert component.bonds[0].effort_setter is component


def test_inputs_of_wrong_shape_are_refused_with_the_argument_named():
    dynamics = InverseDynamics(MACHINE)
    with pytest.raises(ValueError, match='qd_rad_s'):
        dynamics.torques_n_m(np.zeros(3), np.zeros(2), np.zeros(3))
    with pytest.raises(ValueError, match='tip_force_n'):
        dynamics.torques_n_m(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    assert dynamics.torques_n_m(np.zeros(3), np.zeros(3), np.zeros(3)).shape == (3, 1)
