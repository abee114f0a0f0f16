"""hopper_controller: impedance control with alpha modulation (Section 5) and the toe reference.

The core modules (params, impedance, alpha, reference, admittance, controller) import no rclpy; the
``nodes`` subpackage wraps them for ROS 2.
"""
