# Joggers: 8 runners (numpy default_rng(21)) at 2.2-3.0 m/s going back and forth along chords of a
# 52 m circle around (20, 20) at random headings, so they cross the area in every direction; a few
# standing people beside. The vehicle takes over above the circle's centre. A jogger covers the
# safety radius in under a second and crosses the sinking camera's view in a few: the spot free
# when the descent begins is not free at touchdown unless the commander allows for where they run.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 21
people:
  - {name: standing_0, position: [14.0, 26.0]}
  - {name: standing_1, position: [15.0, 26.5]}
  - {name: standing_2, position: [27.0, 13.0]}
walkers:
  - {name: jogger_0, position: [24.6, 9.8], waypoints: [[27.5, -5.0], [17.4, 46.0]], velocity: 2.27}
  - {name: jogger_1, position: [31.2, 15.1], waypoints: [[10.7, -6.9], [46.2, 31.2]], velocity: 2.29}
  - {name: jogger_2, position: [5.9, 28.2], waypoints: [[46.2, 17.3], [-4.0, 30.8]], velocity: 2.74}
  - {name: jogger_3, position: [38.1, 12.2], waypoints: [[45.7, 11.8], [-6.3, 14.2]], velocity: 2.76}
  - {name: jogger_4, position: [31.6, 41.9], waypoints: [[32.0, 44.2], [22.8, -6.9]], velocity: 2.47}
  - {name: jogger_5, position: [21.5, 15.4], waypoints: [[-5.6, 25.9], [42.9, 7.1]], velocity: 2.20}
  - {name: jogger_6, position: [19.8, 33.6], waypoints: [[19.0, 46.0], [22.3, -5.9]], velocity: 2.69}
  - {name: jogger_7, position: [9.7, 33.0], waypoints: [[-0.4, 37.8], [46.7, 15.7]], velocity: 2.35}
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[20.0, 20.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 10.0
  engage: service
