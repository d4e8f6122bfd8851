"""The cascade's composition: the one list of its nodes, the checks a launch runs before they
start and the one-process vehicle.
"""
