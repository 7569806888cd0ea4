# A short mission for sim_vehicle_mission.test (an empty world on sim time): take-off to 4 m, a
# two-point survey, then AUTO.LAND without a landing commander.
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 4.0
  survey:
    waypoints: [[4.0, 0.0], [4.0, 3.0]]
  survey_speed: 2.0
  survey_duration: 0.0
  engage_time: 1.0
  engage: land
