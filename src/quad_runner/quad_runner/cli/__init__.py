"""The ``quad`` commands of quad_runner, registered through the quad_lab.commands entry points."""
