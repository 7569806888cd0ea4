# A busy plaza: 40 people (numpy default_rng(40)) wandering between 8 random waypoints each
# (`wander`, seeded per walker or group) in a 36 m square at 0.8-1.4 m/s: 22 alone, 6 pairs and 2
# groups of three (members share their waypoints and walk together). The vehicle takes over above
# the plaza's centre; any free spot there is crossed within seconds by someone.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 40
walkers:
  - {name: person_0, position: [27.4, 26.2], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 0}, velocity: 1.37}
  - {name: person_1, position: [5.9, 26.1], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 1}, velocity: 1.35}
  - {name: person_2, position: [19.2, 14.8], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 2}, velocity: 1.16}
  - {name: person_3, position: [27.4, 7.6], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 3}, velocity: 0.87}
  - {name: person_4, position: [24.4, 5.4], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 4}, velocity: 0.83}
  - {name: person_5, position: [14.2, 10.8], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 5}, velocity: 1.27}
  - {name: person_6, position: [29.5, 9.5], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 6}, velocity: 0.88}
  - {name: person_7, position: [15.8, 20.9], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 7}, velocity: 1.13}
  - {name: person_8, position: [16.2, 17.8], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 8}, velocity: 1.02}
  - {name: person_9, position: [12.8, 23.9], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 9}, velocity: 0.96}
  - {name: person_10, position: [17.4, 20.4], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 10}, velocity: 0.98}
  - {name: person_11, position: [14.7, 11.8], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 11}, velocity: 0.96}
  - {name: person_12, position: [11.3, 13.4], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 12}, velocity: 1.22}
  - {name: person_13, position: [8.6, 23.8], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 13}, velocity: 1.10}
  - {name: person_14, position: [10.1, 14.5], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 14}, velocity: 1.00}
  - {name: person_15, position: [13.8, 7.6], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 15}, velocity: 1.14}
  - {name: person_16, position: [23.6, 9.2], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 16}, velocity: 0.83}
  - {name: person_17, position: [19.4, 16.4], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 17}, velocity: 0.88}
  - {name: person_18, position: [7.3, 35.4], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 18}, velocity: 1.28}
  - {name: person_19, position: [23.6, 17.6], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 19}, velocity: 1.36}
  - {name: person_20, position: [22.3, 23.1], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 20}, velocity: 0.97}
  - {name: person_21, position: [22.1, 25.1], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 21}, velocity: 1.25}
  - {name: person_22, position: [26.4, 32.2], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 22}, velocity: 0.85, group: group_22}
  - {name: person_23, position: [27.1, 32.7], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 22}, velocity: 0.85, group: group_22}
  - {name: person_24, position: [33.6, 22.7], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 23}, velocity: 0.99, group: group_23}
  - {name: person_25, position: [34.3, 23.2], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 23}, velocity: 0.99, group: group_23}
  - {name: person_26, position: [28.5, 7.9], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 24}, velocity: 0.88, group: group_24}
  - {name: person_27, position: [29.2, 8.4], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 24}, velocity: 0.88, group: group_24}
  - {name: person_28, position: [35.9, 30.3], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 25}, velocity: 1.37, group: group_25}
  - {name: person_29, position: [36.6, 30.8], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 25}, velocity: 1.37, group: group_25}
  - {name: person_30, position: [12.5, 17.7], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 26}, velocity: 0.99, group: group_26}
  - {name: person_31, position: [13.2, 18.2], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 26}, velocity: 0.99, group: group_26}
  - {name: person_32, position: [34.2, 34.3], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 27}, velocity: 1.27, group: group_27}
  - {name: person_33, position: [34.9, 34.8], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 27}, velocity: 1.27, group: group_27}
  - {name: person_34, position: [5.0, 11.4], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 28}, velocity: 1.22, group: group_28}
  - {name: person_35, position: [5.7, 11.9], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 28}, velocity: 1.22, group: group_28}
  - {name: person_36, position: [6.4, 11.4], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 28}, velocity: 1.22, group: group_28}
  - {name: person_37, position: [16.5, 7.2], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 29}, velocity: 1.38, group: group_29}
  - {name: person_38, position: [17.2, 7.7], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 29}, velocity: 1.38, group: group_29}
  - {name: person_39, position: [17.9, 7.2], wander: {area: [[2.0, 2.0], [38.0, 38.0]], points: 8, seed: 29}, velocity: 1.38, group: group_29}
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[20.0, 20.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 10.0
  engage: service
