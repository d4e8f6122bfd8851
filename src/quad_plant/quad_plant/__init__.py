"""6-DOF quadrotor rigid-body simulator (pure numpy core) and its ROS 2 plant node."""
