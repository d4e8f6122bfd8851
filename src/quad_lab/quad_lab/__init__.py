"""ROS-free experiment platform of quad-cascade: scenarios, the lockstep simulator, Monte Carlo,
sweeps and tuning, reproduction of the papers, the parameter-file writer and the quad command
line.
"""
