"""Feasibility of planned joint trajectories for the excavator: the CheckTrajectory service."""
