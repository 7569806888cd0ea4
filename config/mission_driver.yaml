# mission_driver parameters, each with its default (docs/nodes/mission_driver.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
scenario: ''                  # scenario YAML or SDF world whose mission: section is flown (an SDF has no mission: defaults); empty: mission
mission: {home: [0.0, 0.0], takeoff_altitude: 10.0, survey_speed: 2.0, survey_duration: 30.0, engage_time: 30.0, engage: service}  # the mission flown when there is no scenario, with the keys of a scenario's mission: section
setpoint_rate: 20.0           # Hz of the setpoint stream (in 5..100 Hz); older name rate
frame_id: map                 # setpoint frame (a non-empty frame name)
offboard_warmup: 1.5          # s of stream before OFFBOARD is requested (in 1..10 s)
arrival_tolerance: 0.5        # m, arrival at take-off height and at the survey start (in 0.05..5 m); older name tolerance
request_interval: 1.0         # s between repeated requests (in 0.1..10 s)
