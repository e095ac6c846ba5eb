"""Driver interfaces, the robot model, the built-in simulator and the hardware backends."""
