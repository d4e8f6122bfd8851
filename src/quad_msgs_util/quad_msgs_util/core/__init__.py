"""Pure numpy core shared by every package: rotations, measurements, parameter schemas, metrics.

Nothing under a ``core`` package imports rclpy; ``tests/test_core_purity.py`` enforces it.
"""
