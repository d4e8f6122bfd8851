"""rosbag2-compatible MCAP bags: writing, reading (also unfinished files), repair, reports.

Format facts in docs/bags.md: profile ``ros2``; one ``ros2msg`` schema per
type with its dependencies; channels with ``cdr`` encoding, ``offered_qos_profiles`` and
``topic_type_hash``; a bag folder with ``metadata.yaml`` (version 9) beside ``<bag>_0.mcap``.
"""
