"""The ``quad`` commands of quad_bag, registered through the quad_lab.commands entry points."""
