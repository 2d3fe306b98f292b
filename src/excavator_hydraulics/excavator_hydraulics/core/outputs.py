"""What hydraulics_node publishes: each sample's figures and the machine's ratings, by field.

The keys are the fields of excavator_msgs' HydraulicState and HydraulicRatings, so the node and
the offline replay only copy them. :func:`sample_figures` is the node's one call per setpoint,
in plain floats; :func:`figures` is the same over N samples at once (the replay's), and the two
are equal to the last bit.
"""

from . import power
from .hydraulics import evaluate, sample_values

# HydraulicState's arrays per cylinder, bool flags per cylinder, per joint, and per-sample totals.
PER_CYLINDER = ('fed_chamber_pressure_pa', 'return_chamber_pressure_pa',
                'cylinder_pressure_drop_pa', 'valve_pressure_drop_pa', 'fed_pressure_margin',
                'return_pressure_margin', 'flow_demand_m3_s', 'valve_capacity_m3_s',
                'flow_margin_m3_s')
FLAGS = ('cavitating', 'above_relief')
PER_JOINT = ('joint_power_w',)
TOTALS = ('total_joint_power_w', 'total_flow_demand_m3_s', 'hydraulic_power_w',
          'engine_power_w')
# The HydraulicState field's name in the core's state where they differ.
STATE_NAMES = {'fed_pressure_margin': 'pressure_margin'}


def figures(model, force_n, velocity_m_s, torque_n_m, rate_rad_s) -> dict:
    """Return HydraulicState's figures of N samples: (cylinders or joints, N) or (N,) totals."""
    state = evaluate(model, force_n, velocity_m_s, torque_n_m, rate_rad_s)
    result = {name: getattr(state, STATE_NAMES.get(name, name))
              for name in PER_CYLINDER + FLAGS + PER_JOINT}
    result.update(sample_totals(model, state))
    return result


def sample_totals(model, state) -> dict:
    """Return HydraulicState's totals (N,) of a state: the powers and the pump's flow.

    The pump delivers each sample's sum of flow demands at the supply pressure; the engine
    gives that power through the pump's and the drive's efficiencies.
    """
    return _totals(model, state.total_joint_power_w, state.total_cylinder_power_w,
                   state.total_flow_m3_s)


def _totals(model, joint_power_w, cylinder_power_w, flow_m3_s) -> dict:
    return {
        'total_joint_power_w': joint_power_w,
        'total_flow_demand_m3_s': flow_m3_s,
        'hydraulic_power_w': cylinder_power_w,
        'engine_power_w': power.engine_power_w(
            power.supply_power_w(model.supply_pressure_pa, flow_m3_s),
            model.pump_overall_efficiency, model.drive_efficiency),
    }


def sample_figures(model, force_n, velocity_m_s, torque_n_m, rate_rad_s) -> dict:
    """Return one sample's HydraulicState figures: lists per cylinder or joint, floats for totals.

    The inputs are one sample's sequences of floats; computed in plain floats
    (``hydraulics.sample_values``), the result is column 0 of :func:`figures` to the last bit.
    """
    values = sample_values(model, force_n, velocity_m_s, torque_n_m, rate_rad_s)
    result = {name: values[STATE_NAMES.get(name, name)]
              for name in PER_CYLINDER + FLAGS + PER_JOINT}
    result.update(_totals(model, values['total_joint_power_w'],
                          values['total_cylinder_power_w'], values['total_flow_m3_s']))
    return result


def ratings(model) -> dict:
    """Return HydraulicRatings' figures: the constants each sample is judged against."""
    return {'rated_pump_flow_m3_s': model.rated_pump_flow_m3_s,
            'available_engine_power_w': model.available_engine_power_w,
            'supply_pressure_pa': model.supply_pressure_pa,
            'relief_pressure_pa': model.relief_pressure_pa}
