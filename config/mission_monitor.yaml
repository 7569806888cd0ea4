# mission_monitor parameters, each with its default (docs/nodes/mission_monitor.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
summary_path: mission_monitor.json  # JSON file, relative to ROS_HOME (a file name)
max_duration: 300.0           # s of sim time after which the mission ends (timeout) (> 0 s)
linger: 1.0                   # s of sim time after touchdown before the mission ends (>= 0 s)
intruder: ''                  # walker sent onto the active target; empty: none
intrude_on: DESCEND           # the commander state that sends the intruder (APPROACH or DESCEND)
intrude_timing: now           # now: the intruder walks at its own speed; touchdown: at the speed (0.3-2.0 m/s) that brings it onto the target as the vehicle touches down, updated as the vehicle goes (rest of the approach at approach_speed, then altitude / land_speed; from mavros/local_position/pose), so it enters the safety radius in the descent's last seconds (now or touchdown)
land_speed: 0.7               # m/s, the vehicle's AUTO.LAND speed (> 0 m/s)
approach_speed: 3.0           # m/s, the mean speed of the rest of an approach (> 0 m/s)
paced_walker: ''              # a walker paced to reach paced_goal at touchdown (above); empty: none
paced_goal: [0.0, 0.0]        # [x, y] m the paced walker walks to (its own waypoint) ([x, y] of finite numbers)
safety_radius: 2.0            # m, the radius the intruder is sent into (> 0 m)
fault: ''                     # the injected fault: empty (none), stop_map, freeze_bridge or kill_detector ('', stop_map, freeze_bridge or kill_detector)
map_node: /temporal_octomap   # the node stop_map kills (a node name)
detector_node: /point_cloud_generator  # the node kill_detector kills (a node name)
bridge_node: /mavros          # the node freeze_bridge stops (a node name)
freeze_duration: 3.0          # s the bridge stays stopped (freeze_bridge) (in (0, 60] s)
