# people_tracker defaults (docs/nodes/people_tracker.md has every parameter).
min_hits: 4                   # consecutive detections that confirm a track
max_age: 3.0                  # s without a detection before a track is deleted
gate: 3.5                     # Mahalanobis distance (sigmas) beyond which a detection cannot join a track
merge_radius: 0.5             # m, detections (and tracks) closer than this are one person
process_noise: 0.4            # m/s^2, std of the white acceleration of the constant-velocity model
measurement_noise: 0.2        # m, std of a detection's position
initial_velocity_std: 1.5     # m/s, velocity std of a new track
max_position_std: 2.0         # m, cap of a track's position std (long gaps)
max_velocity_std: 2.0         # m/s, cap of a track's velocity std
max_coast: 15.0               # s an unseen confirmed track out of the camera's view is kept (>= max_age)
view_margin: 2.0              # m, the image's border band: detections there count with border_noise; a track counts as in view 2 x this inside
border_noise: 1.0             # m, std of a detection in the border band (a person cut by the border)
frame_id: map                 # frame of the tracks (the clouds are transformed into it)
tf_timeout: 0.1               # s to wait for the cloud's transform
max_points: 1000              # a cloud with more points (or rows) is refused: the budget of one message
max_stamp_lead: 1.0           # s; a cloud stamped further ahead of now is refused (before any tf lookup)
max_stamp_age: 10.0           # s; a cloud stamped further behind now is refused
