"""The one entry point of the hydraulics chain: forces and speeds in, every margin out.

``HydraulicModel`` is the constant part taken from the machine once (areas precomputed, shaped
(cylinders, 1) to broadcast over samples); :func:`evaluate` is the chain over (cylinders, N)
arrays (torques and rates (joints, N)), and :func:`evaluate_sample` its one-sample twin in plain
floats for the node's 1 kHz path, with the same numbers and the same (., 1)-shaped result.
"""

from dataclasses import dataclass, field, replace
import math

import numpy as np

from . import power, pressures, valves
from .cycle import CycleInputs


SIZE_FIELDS = ('bore_m', 'rod_diameter_m', 'orifice_diameter_m', 'meter_out_area_ratio')


@dataclass(frozen=True)
class HydraulicModel:
    """Sizes and ratings the chain needs, taken from a ``Machine`` (or resized by sizing)."""

    bore_m: np.ndarray
    rod_diameter_m: np.ndarray
    orifice_diameter_m: np.ndarray
    meter_out_area_ratio: np.ndarray
    supply_pressure_pa: float
    tank_pressure_pa: float
    relief_pressure_pa: float
    vapour_pressure_pa: float
    oil_density_kg_m3: float
    discharge_coefficient: float
    rated_pump_flow_m3_s: float
    pump_volumetric_efficiency: float
    pump_overall_efficiency: float
    drive_efficiency: float
    available_engine_power_w: float
    cap_area_m2: np.ndarray = field(init=False, repr=False)
    annulus_area_m2: np.ndarray = field(init=False, repr=False)
    orifice_area_m2: np.ndarray = field(init=False, repr=False)
    meter_out_ratio_column: np.ndarray = field(init=False, repr=False)
    # Per cylinder (cap area, annulus area, port area, meter-out ratio) in floats: evaluate_sample.
    cylinder_constants: tuple = field(init=False, repr=False)

    def __post_init__(self):
        for name in SIZE_FIELDS:
            array = np.array(getattr(self, name), dtype=float).reshape(-1)
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        if np.any(self.rod_diameter_m >= self.bore_m):
            raise ValueError(f'rod_diameter_m {self.rod_diameter_m} must be below bore_m '
                             f'{self.bore_m}')
        cap = valves.orifice_area_m2(self.bore_m)
        object.__setattr__(self, 'cap_area_m2', cap.reshape(-1, 1))
        object.__setattr__(self, 'annulus_area_m2',
                           (cap - valves.orifice_area_m2(self.rod_diameter_m)).reshape(-1, 1))
        object.__setattr__(self, 'orifice_area_m2',
                           valves.orifice_area_m2(self.orifice_diameter_m).reshape(-1, 1))
        object.__setattr__(self, 'meter_out_ratio_column',
                           self.meter_out_area_ratio.reshape(-1, 1))
        object.__setattr__(self, 'cylinder_constants', tuple(zip(*(
            np.broadcast_to(a, self.cap_area_m2.shape)[:, 0].tolist()
            for a in (self.cap_area_m2, self.annulus_area_m2, self.orifice_area_m2,
                      self.meter_out_ratio_column)))))

    @classmethod
    def from_machine(cls, machine) -> 'HydraulicModel':
        """Take cylinder, valve, pump and engine data from an excavator_description Machine."""
        hydraulics, pump, engine = machine.hydraulics, machine.pump, machine.engine
        return cls(
            bore_m=[c.bore_m for c in machine.cylinders],
            rod_diameter_m=[c.rod_diameter_m for c in machine.cylinders],
            orifice_diameter_m=hydraulics.orifice_diameter_m,
            meter_out_area_ratio=hydraulics.meter_out_area_ratio,
            supply_pressure_pa=hydraulics.supply_pressure_pa,
            tank_pressure_pa=hydraulics.tank_pressure_pa,
            relief_pressure_pa=hydraulics.relief_pressure_pa,
            vapour_pressure_pa=hydraulics.vapour_pressure_pa,
            oil_density_kg_m3=hydraulics.oil_density_kg_m3,
            discharge_coefficient=hydraulics.discharge_coefficient,
            rated_pump_flow_m3_s=pump.rated_flow_m3_s,
            pump_volumetric_efficiency=pump.volumetric_efficiency,
            pump_overall_efficiency=pump.overall_efficiency,
            drive_efficiency=pump.drive_efficiency,
            available_engine_power_w=power.available_engine_power_w(
                engine.rated_power_w, engine.pto_power_fraction),
        )

    def resized(self, **sizes) -> 'HydraulicModel':
        """Return a copy with other bores, rods, ports or meter-out ratios (areas recomputed)."""
        unknown = set(sizes) - set(SIZE_FIELDS)
        if unknown:
            raise TypeError(f'resized: not a size field: {sorted(unknown)}')
        return replace(self, **{k: v for k, v in sizes.items() if v is not None})


@dataclass(frozen=True)
class HydraulicState:
    """Per cylinder (per joint for joint power) and sample, or per sample (N,) for totals.

    Pressures are gauge.
    """

    cap_side: np.ndarray
    working_area_m2: np.ndarray
    cylinder_pressure_drop_pa: np.ndarray
    fed_chamber_pressure_pa: np.ndarray
    return_chamber_pressure_pa: np.ndarray
    valve_pressure_drop_pa: np.ndarray
    pressure_margin: np.ndarray
    return_pressure_margin: np.ndarray
    flow_demand_m3_s: np.ndarray
    valve_capacity_m3_s: np.ndarray
    flow_margin_m3_s: np.ndarray
    undersized: np.ndarray
    cavitating: np.ndarray
    above_relief: np.ndarray
    joint_power_w: np.ndarray
    cylinder_power_w: np.ndarray
    total_joint_power_w: np.ndarray
    total_cylinder_power_w: np.ndarray
    total_flow_m3_s: np.ndarray


def evaluate(model: HydraulicModel, force_n, velocity_m_s, torque_n_m, rate_rad_s):
    """Run the chain on (cylinders or joints, N) arrays, or on one sample's 1-D arrays."""
    force_n, velocity_m_s, torque_n_m, rate_rad_s = (
        np.asarray(a, dtype=float).reshape(len(a), -1)
        for a in (force_n, velocity_m_s, torque_n_m, rate_rad_s))
    cap_side = pressures.cap_side_fed(force_n, velocity_m_s)
    fed, back = pressures.fed_and_return_areas_m2(
        cap_side, model.cap_area_m2, model.annulus_area_m2)
    drop = pressures.cylinder_pressure_drop_pa(force_n, cap_side, fed)
    valve_drop, return_drop = pressures.orifice_drops_pa(
        drop, fed, back, model.supply_pressure_pa, model.tank_pressure_pa,
        model.meter_out_ratio_column)
    fed_pressure = model.supply_pressure_pa - valve_drop
    return_pressure = model.tank_pressure_pa + return_drop
    demand = pressures.flow_demand_m3_s(fed, velocity_m_s)
    capacity = valves.valve_capacity_m3_s(model.orifice_area_m2, valve_drop,
                                          model.discharge_coefficient, model.oil_density_kg_m3)
    joint = power.joint_power_w(torque_n_m, rate_rad_s)
    cylinder = power.cylinder_power_w(force_n, velocity_m_s)
    return HydraulicState(
        cap_side=cap_side,
        working_area_m2=fed,
        cylinder_pressure_drop_pa=drop,
        fed_chamber_pressure_pa=fed_pressure,
        return_chamber_pressure_pa=return_pressure,
        valve_pressure_drop_pa=valve_drop,
        pressure_margin=pressures.pressure_margin(valve_drop, model.supply_pressure_pa),
        return_pressure_margin=pressures.return_pressure_margin(
            return_pressure, model.relief_pressure_pa, model.tank_pressure_pa),
        flow_demand_m3_s=demand,
        valve_capacity_m3_s=capacity,
        flow_margin_m3_s=valves.flow_margin_m3_s(capacity, demand),
        undersized=valve_drop <= 0.0,
        cavitating=fed_pressure < model.vapour_pressure_pa,
        above_relief=return_pressure > model.relief_pressure_pa,
        joint_power_w=joint,
        cylinder_power_w=cylinder,
        total_joint_power_w=joint.sum(axis=0),
        total_cylinder_power_w=cylinder.sum(axis=0),
        total_flow_m3_s=demand.sum(axis=0),
    )


# HydraulicState's per-cylinder float fields, in the order _sample_rows gives them; its flags.
SAMPLE_ROWS = ('working_area_m2', 'cylinder_pressure_drop_pa', 'fed_chamber_pressure_pa',
               'return_chamber_pressure_pa', 'valve_pressure_drop_pa', 'pressure_margin',
               'return_pressure_margin', 'flow_demand_m3_s', 'valve_capacity_m3_s',
               'flow_margin_m3_s', 'cylinder_power_w')
SAMPLE_FLAGS = ('cap_side', 'undersized', 'cavitating', 'above_relief')


def _sample_rows(model: HydraulicModel, force_n, velocity_m_s, torque_n_m, rate_rad_s):
    """Return one sample's figures in plain floats: per-cylinder rows, flags, joints, totals.

    Rows hold SAMPLE_ROWS, flags SAMPLE_FLAGS; the totals are the joint power, the cylinder
    power and the flow. The same rules as the vectorized modules, in the same order, so the
    numbers are the same.
    """
    supply, tank = model.supply_pressure_pa, model.tank_pressure_pa
    relief, vapour = model.relief_pressure_pa, model.vapour_pressure_pa
    coefficient, density = model.discharge_coefficient, model.oil_density_kg_m3
    rows, flags = [], []
    total_power = total_flow = 0.0
    for force, velocity, (cap, annulus, port, ratio) in zip(
            force_n, velocity_m_s, model.cylinder_constants):
        cap_side = velocity > 0.0 or (velocity == 0.0 and force >= 0.0)
        fed, back = (cap, annulus) if cap_side else (annulus, cap)
        drop = (force if cap_side else -force) / fed
        weight_out = back * back / (ratio * ratio)
        share = ((supply - drop) * fed - tank * back) / (fed * fed * fed + back * weight_out)
        valve_drop = fed * fed * share
        fed_pressure = supply - valve_drop
        return_pressure = tank + weight_out * share
        demand = fed * abs(velocity)
        capacity = coefficient * port * math.sqrt(2.0 * max(valve_drop, 0.0) / density)
        power = force * velocity
        rows.append((fed, drop, fed_pressure, return_pressure, valve_drop, valve_drop / supply,
                     (relief - return_pressure) / (relief - tank), demand, capacity,
                     capacity - demand, power))
        flags.append((cap_side, valve_drop <= 0.0, fed_pressure < vapour,
                      return_pressure > relief))
        total_power, total_flow = total_power + power, total_flow + demand
    joint = [torque * rate for torque, rate in zip(torque_n_m, rate_rad_s)]
    return rows, flags, joint, (sum(joint), total_power, total_flow)


def evaluate_sample(model: HydraulicModel, force_n, velocity_m_s, torque_n_m, rate_rad_s):
    """Return :func:`evaluate` of one sample, computed in plain floats (the node's path).

    Inputs are sequences of floats (lists, array.array); the numbers are evaluate's (the tests
    hold them to 1e-12), the arrays (cylinders, 1) as from it.
    """
    rows, flags, joint, totals = _sample_rows(model, force_n, velocity_m_s, torque_n_m,
                                              rate_rad_s)
    values = np.array(rows).T[:, :, None]
    flags = np.array(flags).T[:, :, None]
    totals = np.array(totals)
    return HydraulicState(
        flags[0], *values[:5], *values[5:10], flags[1], flags[2], flags[3],
        np.array(joint)[:, None], values[10], totals[0:1], totals[1:2], totals[2:3])


def sample_values(model: HydraulicModel, force_n, velocity_m_s, torque_n_m, rate_rad_s) -> dict:
    """Return :func:`evaluate_sample`'s fields as lists of floats or bools (totals as floats).

    No array at all: what a message's float64[] fields take as ``array('d', list)``.
    """
    rows, flags, joint, totals = _sample_rows(model, force_n, velocity_m_s, torque_n_m,
                                              rate_rad_s)
    values = dict(zip(SAMPLE_ROWS, map(list, zip(*rows))))
    values.update(zip(SAMPLE_FLAGS, map(list, zip(*flags))))
    values['joint_power_w'] = joint
    values.update(zip(('total_joint_power_w', 'total_cylinder_power_w', 'total_flow_m3_s'),
                      totals))
    return values


def evaluate_cycle(model: HydraulicModel, inputs: CycleInputs) -> HydraulicState:
    """Run the chain over a whole cycle."""
    return evaluate(model, inputs.force_n, inputs.velocity_m_s, inputs.torque_n_m,
                    inputs.rate_rad_s)


@dataclass(frozen=True)
class CycleSummary:
    """Cycle-level figures: worst margins and counts per cylinder, pump and engine check."""

    peak_pressure_drop_pa: np.ndarray
    min_pressure_margin: np.ndarray
    min_return_pressure_margin: np.ndarray
    min_fed_chamber_pressure_pa: np.ndarray
    peak_return_chamber_pressure_pa: np.ndarray
    min_flow_margin_m3_s: np.ndarray
    peak_flow_demand_ratio: np.ndarray
    undersized_samples: np.ndarray
    flow_short_samples: np.ndarray
    cavitation_samples: np.ndarray
    above_relief_samples: np.ndarray
    peak_joint_power_w: np.ndarray
    peak_total_joint_power_w: float
    pump_flow_m3_s: float
    pump_displacement_flow_m3_s: float
    supply_power_w: float
    engine_power_w: float
    available_engine_power_w: float
    rated_pump_flow_m3_s: float

    @property
    def pump_flow_within_rating(self) -> bool:
        return self.pump_flow_m3_s <= self.rated_pump_flow_m3_s

    @property
    def engine_within_rating(self) -> bool:
        return self.engine_power_w <= self.available_engine_power_w


def flow_demand_ratio(state: HydraulicState) -> np.ndarray:
    """Return demand over full-open capacity per sample: > 1 where the valve is short of flow.

    No demand is 0; a demand with no capacity left (undersized) is infinite.
    """
    demand, capacity = state.flow_demand_m3_s, state.valve_capacity_m3_s
    no_capacity = np.where(demand > 0.0, np.inf, 0.0)
    return np.divide(demand, capacity, out=no_capacity, where=capacity > 0.0)


def summarize(model: HydraulicModel, state: HydraulicState) -> CycleSummary:
    """Reduce a cycle's state to its worst margins and rating counts, pump flow and engine power.

    The pump is rated by the flow it delivers; its displacement flow (at the shaft, before
    leakage) is that over the volumetric efficiency. The engine drives a constant-pressure
    supply, so it must give p_s times the pump flow through pump and drive efficiencies.
    """
    pump_flow = power.pump_flow_m3_s(state.flow_demand_m3_s)
    supply = power.supply_power_w(model.supply_pressure_pa, pump_flow)
    return CycleSummary(
        peak_pressure_drop_pa=state.cylinder_pressure_drop_pa.max(axis=1),
        min_pressure_margin=state.pressure_margin.min(axis=1),
        min_return_pressure_margin=state.return_pressure_margin.min(axis=1),
        min_fed_chamber_pressure_pa=state.fed_chamber_pressure_pa.min(axis=1),
        peak_return_chamber_pressure_pa=state.return_chamber_pressure_pa.max(axis=1),
        min_flow_margin_m3_s=state.flow_margin_m3_s.min(axis=1),
        peak_flow_demand_ratio=flow_demand_ratio(state).max(axis=1),
        undersized_samples=state.undersized.sum(axis=1),
        flow_short_samples=(state.flow_margin_m3_s < 0.0).sum(axis=1),
        cavitation_samples=state.cavitating.sum(axis=1),
        above_relief_samples=state.above_relief.sum(axis=1),
        peak_joint_power_w=np.abs(state.joint_power_w).max(axis=1),
        peak_total_joint_power_w=float(np.abs(state.total_joint_power_w).max()),
        pump_flow_m3_s=pump_flow,
        pump_displacement_flow_m3_s=pump_flow / model.pump_volumetric_efficiency,
        supply_power_w=supply,
        engine_power_w=power.engine_power_w(supply, model.pump_overall_efficiency,
                                            model.drive_efficiency),
        available_engine_power_w=model.available_engine_power_w,
        rated_pump_flow_m3_s=model.rated_pump_flow_m3_s,
    )
