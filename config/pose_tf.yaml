# pose_tf parameters, each with its default (docs/nodes/pose_tf.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
publish: auto                 # auto: publish only while no other node publishes the transform; true: always (one of auto, true)
frame_id: map                 # parent frame (the MAVROS local ENU frame) (a non-empty frame name)
child_frame_id: base_link     # the vehicle frame (a non-empty frame name)
other_timeout: 1.0            # s after the last transform of another publisher before auto publishes (a finite number > 0 s)
