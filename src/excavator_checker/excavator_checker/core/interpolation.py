"""A joint trajectory's points joined as joint_trajectory_controller joins them, then sampled.

ros2_controllers' joint_trajectory_controller, ``spline`` interpolation (Jazzy documentation,
https://docs.ros.org/en/jazzy/p/joint_trajectory_controller/doc/trajectory.html): positions only
are joined linearly, positions and velocities by cubics, positions, velocities and accelerations
by quintics. Each is the Hermite polynomial of a segment matching the given derivatives at both
its points, which is what scipy's ``BPoly.from_derivatives`` builds from one, two or three
derivatives per point. A uniform time scaling t -> t0 + k (t - t0) keeps the path and divides
velocities by k and accelerations by k^2; Hermite interpolation commutes with it, so the
scaled points' spline is the original one at t0 + (t - t0) / k.
"""

from dataclasses import dataclass
from functools import cached_property

from excavator_trajectory.core.quintic import grid_count, JointSamples
import numpy as np
from scipy.interpolate import BPoly

# The point fields, in the order of the derivatives they give.
DERIVATIVES = ('positions', 'velocities', 'accelerations')
SPLINES = {1: 'linear', 2: 'cubic', 3: 'quintic'}


@dataclass(frozen=True)
class JointPath:
    """Points of a trajectory: times (M,) and per joint (joints, M) each derivative given.

    ``derivatives`` holds positions, then velocities and accelerations if the points have them.
    """

    time_s: np.ndarray
    derivatives: tuple

    @property
    def start_s(self) -> float:
        return float(self.time_s[0])

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def spline_kind(self) -> str:
        """Which of joint_trajectory_controller's splines joins the points."""
        return SPLINES[len(self.derivatives)]

    @cached_property
    def _splines(self) -> tuple:
        """Return the spline and its first two derivatives (zero where the degree is lower)."""
        spline = BPoly.from_derivatives(self.time_s, np.stack(self.derivatives, axis=1).T)
        return spline, spline.derivative(1), spline.derivative(2)

    def scaled(self, factor: float) -> 'JointPath':
        """Return the same path ``factor`` times as long: velocities / k, accelerations / k^2."""
        return JointPath(self.start_s + (self.time_s - self.start_s) * factor,
                         tuple(d / factor ** order for order, d in enumerate(self.derivatives)))

    def sample(self, duration_s: float, rate_hz: float) -> JointSamples:
        """Sample the path scaled uniformly to ``duration_s`` on :func:`sample_times`."""
        factor = duration_s / self.duration_s
        time_s = sample_times(self.start_s, duration_s, rate_hz)
        original_s = self.start_s + (time_s - self.start_s) / factor
        position, velocity, acceleration = (
            spline(original_s).T / factor ** order for order, spline in enumerate(self._splines))
        return JointSamples(time_s, position, velocity, acceleration)


def sample_times(start_s: float, duration_s: float, rate_hz: float) -> np.ndarray:
    """Return the stack's setpoint grid start + k / rate over the duration, ending at its end.

    trajectory_node's grid (``grid_count``: to the first point at or past the end), its last
    point moved to the end, where the path is defined.
    """
    offsets = np.arange(grid_count(duration_s, rate_hz)) / rate_hz
    return start_s + np.minimum(offsets, duration_s)
