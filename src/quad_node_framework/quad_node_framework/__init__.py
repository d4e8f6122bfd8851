"""The rclpy node framework every quad-cascade node is built on: the parameter bridge from core
schemas, live parameters, the node base, run_node and its clean shutdown.
"""
