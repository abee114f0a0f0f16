"""A minimal robot-interface backend for the hopper plant node (README: "Writing a driver for your robot")."""
