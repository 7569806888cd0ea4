# mission_driver defaults (docs/nodes/mission_driver.md). The mission itself comes from ~scenario's mission:
# section; without a scenario, from ~mission below (same keys).
rate: 20.0                 # Hz setpoint stream
offboard_warmup: 1.5       # s of stream before OFFBOARD is requested
tolerance: 0.5             # m, arrival at take-off height and survey start
request_interval: 1.0      # s between repeated requests
frame_id: map
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey_speed: 2.0
  survey_duration: 30.0
  engage_time: 30.0
  engage: service
