"""Topic names, QoS profiles, message conversions, rotations and shared metrics for quad-cascade."""
