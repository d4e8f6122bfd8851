"""quad_core: the ROS-free numpy core every quad-cascade package shares.

Rotations (REP 103 conventions), measurement and reference types, parameter schemas and the
name registry, tracking metrics, vehicle parameter sets, the loop-controller base and the
reusable control blocks (RISE integrator, fuzzy systems, robust filter, setpoint filters).
Nothing here imports rclpy or a message package (``test/test_purity.py``); it installs with
``pip install src/quad_core`` into an environment that holds only numpy.
"""
