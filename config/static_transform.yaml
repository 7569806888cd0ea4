# static_transform parameters, each with its default (docs/nodes/static_transform.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
frame_id: base_link           # parent frame (a non-empty frame name)
child_frame_id: ''            # child frame (a non-empty frame name)
xyz: [0.0, 0.0, 0.0]          # m, translation ([x, y, z]: 3 finite numbers (m))
rpy: [0.0, 0.0, 0.0]          # rad, roll about x, then pitch about y, then yaw about z, in the parent's fixed axes (as in URDF) ([roll, pitch, yaw]: 3 finite numbers (rad))
