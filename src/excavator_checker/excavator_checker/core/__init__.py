"""The checker's science: JTC-style interpolation, request rules and feasibility (no rclpy)."""
