"""The ROS side every quad-cascade node shares: topic names, QoS profiles, message conversions, node
support, the MCAP bag library, recorder and player."""
