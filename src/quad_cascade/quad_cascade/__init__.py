"""The cascade's composition: the one list of its nodes, the checks a launch runs before they
start, the one-process vehicle and the parameter tables generated from the nodes.
"""
