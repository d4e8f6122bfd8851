"""The graph runner of quad-cascade: starts the nodes as processes on their own ROS domain,
monitors and reports a flight (quad fly, quad demo), fleets.
"""
