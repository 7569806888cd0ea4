<launch>
  <!-- The landing commander: landing-zone search + landing state machine over MAVROS; see docs/nodes/landing_commander.md.
       Every tunable is an arg (defaults = config/landing_commander.yaml); topics are remappable. -->
  <arg name="safety_dist" default="2.0" doc="m, safety radius around every occupied (and unknown) cell"/>
  <arg name="safety_mode" default="kernel" doc="kernel (the paper's mean kernel, a square of side 2k+1) | clearance (Euclidean disc)"/>
  <arg name="occupied_threshold" default="50" doc="grid value from which a cell counts as occupied"/>
  <arg name="unknown_is_free" default="false" doc="true: unknown cells may be landed on (unsafe); the border band never is"/>
  <arg name="selection" default="nearest" doc="nearest | score (distance weighed against clearance)"/>
  <arg name="selection_margin" default="0.5" doc="m beyond safety_dist a new target must be free; a chosen one stays valid within safety_dist (hysteresis)"/>
  <arg name="fcu_timeout" default="1.5" doc="s without FCU messages (state, extended_state, pose): the link counts as lost"/>
  <arg name="land_to_base" default="false" doc="search from home (mavros/home_position/home; the local origin until it comes) instead of the vehicle"/>
  <arg name="max_targets" default="20" doc="targets published, best first"/>
  <arg name="score_clearance_weight" default="2.0" doc="m of extra flight per m of clearance below the goal (selection: score)"/>
  <arg name="score_clearance_goal" default="4.0" doc="m, clearance that costs nothing; also the cap of published clearances"/>
  <arg name="score_pool" default="64" doc="nearest candidates ranked by score"/>
  <arg name="dynamic_stride" default="false"/>
  <arg name="stride_coef" default="0.02" doc="a of Eq. 4 (initial value; corrected from the measured times)"/>
  <arg name="target_proc_time" default="20.0" doc="ms, T of Eq. 4"/>
  <arg name="minimum_stride" default="1"/>
  <arg name="max_candidates" default="1000000" doc="candidates at most per map: the stride is raised beyond (bounds the k-d tree)"/>
  <arg name="max_cells" default="9000000" doc="width x height of an acceptable grid"/>
  <arg name="min_resolution" default="0.05" doc="m, finest acceptable grid resolution"/>
  <arg name="max_resolution" default="10.0" doc="m, coarsest acceptable grid resolution"/>
  <arg name="max_extent" default="5000.0" doc="m, largest grid side and distance of its corners from the frame origin"/>
  <arg name="max_stamp_lead" default="0.5" doc="s a header.stamp / map_load_time may lie ahead of now"/>
  <arg name="max_stamp_age" default="60.0" doc="s, an older stamp is from another clock: dropped"/>
  <arg name="approach_altitude" default="10.0" doc="m (local frame z)"/>
  <arg name="arrival_tolerance" default="0.3" doc="m, 3-D distance to the approach setpoint that counts as arrived"/>
  <arg name="map_timeout" default="3.0" doc="s without a valid map, or since its oldest stamp -> hold, never descend"/>
  <arg name="walking_speed" default="1.5" doc="m/s of an unseen person: a map older than safety_dist / walking_speed pauses the last part of the descent"/>
  <arg name="max_target_distance" default="100.0" doc="m, horizontal: a target farther from the vehicle is never selected"/>
  <arg name="descent" default="auto_land" doc="auto_land (PX4 AUTO.LAND, the paper) | offboard (controlled descent)"/>
  <arg name="descent_rate" default="1.0" doc="m/s, descent: offboard"/>
  <arg name="land_speed" default="0.7" doc="m/s, AUTO.LAND's descent speed (PX4 MPC_LAND_SPEED), for the expected touchdown (predict)"/>
  <arg name="touchdown_margin" default="2.0" doc="s after the expected touchdown a predicted path must keep clear of the target (predict)"/>
  <arg name="path_min_speed" default="0.5" doc="m/s below which (or below prediction_sigma velocity stds) a track counts as standing (predict)"/>
  <arg name="offboard_warmup" default="1.0" doc="s of setpoint stream before OFFBOARD is requested (>= 1)"/>
  <arg name="request_interval" default="1.0" doc="s between repeated set_mode requests"/>
  <arg name="engage_on_offboard" default="true" doc="a pilot's switch to OFFBOARD engages (the authors' behaviour)"/>
  <arg name="auto_engage" default="false" doc="engage as soon as the vehicle is armed and airborne"/>
  <arg name="setpoint_rate" default="30.0" doc="Hz (20..200)"/>
  <arg name="frame_id" default="map" doc="setpoint and target frame (MAVROS local frame)"/>
  <arg name="pose_source" default="topic" doc="topic (mavros/local_position/pose) | tf (frame_id -> base_frame)"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="predict" default="false" doc="true: the cells the tracked people may reach are obstacles too (beyond the paper)"/>
  <arg name="prediction_horizon" default="3.0" doc="s of each track's path marked (predict)"/>
  <arg name="prediction_sigma" default="2.0" doc="standard deviations of position uncertainty widening the path (predict)"/>
  <arg name="prediction_max_std" default="0.5" doc="m, cap of the position std that widens the path (predict)"/>
  <arg name="person_radius" default="0.4" doc="m, body radius around the predicted path (predict)"/>
  <arg name="tracks" default="/people_tracker/tracks" doc="input safety_pipeline/Tracks (predict)"/>
  <arg name="map" default="/projected_map" doc="input OccupancyGrid"/>
  <arg name="mavros" default="/mavros" doc="MAVROS namespace"/>
  <arg name="setpoint_topic" default="$(arg mavros)/setpoint_position/local" doc="where the setpoints go"/>
  <arg name="set_mode_service" default="$(arg mavros)/set_mode" doc="the mode service called"/>
  <arg name="name" default="landing_commander"/>
  <arg name="output" default="screen"/>
  <node pkg="safety_pipeline" type="landing_commander" name="$(arg name)" output="$(arg output)">
    <rosparam command="load" file="$(find safety_pipeline)/config/landing_commander.yaml"/>
    <param name="safety_dist" value="$(arg safety_dist)"/>
    <param name="safety_mode" value="$(arg safety_mode)"/>
    <param name="occupied_threshold" value="$(arg occupied_threshold)"/>
    <param name="unknown_is_free" value="$(arg unknown_is_free)"/>
    <param name="selection" value="$(arg selection)"/>
    <param name="selection_margin" value="$(arg selection_margin)"/>
    <param name="fcu_timeout" value="$(arg fcu_timeout)"/>
    <param name="land_to_base" value="$(arg land_to_base)"/>
    <param name="max_targets" value="$(arg max_targets)"/>
    <param name="score_clearance_weight" value="$(arg score_clearance_weight)"/>
    <param name="score_clearance_goal" value="$(arg score_clearance_goal)"/>
    <param name="score_pool" value="$(arg score_pool)"/>
    <param name="dynamic_stride" value="$(arg dynamic_stride)"/>
    <param name="stride_coef" value="$(arg stride_coef)"/>
    <param name="target_proc_time" value="$(arg target_proc_time)"/>
    <param name="minimum_stride" value="$(arg minimum_stride)"/>
    <param name="max_candidates" value="$(arg max_candidates)"/>
    <param name="max_cells" value="$(arg max_cells)"/>
    <param name="min_resolution" value="$(arg min_resolution)"/>
    <param name="max_resolution" value="$(arg max_resolution)"/>
    <param name="max_extent" value="$(arg max_extent)"/>
    <param name="max_stamp_lead" value="$(arg max_stamp_lead)"/>
    <param name="max_stamp_age" value="$(arg max_stamp_age)"/>
    <param name="approach_altitude" value="$(arg approach_altitude)"/>
    <param name="arrival_tolerance" value="$(arg arrival_tolerance)"/>
    <param name="map_timeout" value="$(arg map_timeout)"/>
    <param name="walking_speed" value="$(arg walking_speed)"/>
    <param name="max_target_distance" value="$(arg max_target_distance)"/>
    <param name="descent" value="$(arg descent)"/>
    <param name="descent_rate" value="$(arg descent_rate)"/>
    <param name="land_speed" value="$(arg land_speed)"/>
    <param name="touchdown_margin" value="$(arg touchdown_margin)"/>
    <param name="path_min_speed" value="$(arg path_min_speed)"/>
    <param name="offboard_warmup" value="$(arg offboard_warmup)"/>
    <param name="request_interval" value="$(arg request_interval)"/>
    <param name="engage_on_offboard" value="$(arg engage_on_offboard)"/>
    <param name="auto_engage" value="$(arg auto_engage)"/>
    <param name="setpoint_rate" value="$(arg setpoint_rate)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="pose_source" value="$(arg pose_source)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="predict" value="$(arg predict)"/>
    <param name="prediction_horizon" value="$(arg prediction_horizon)"/>
    <param name="prediction_sigma" value="$(arg prediction_sigma)"/>
    <param name="prediction_max_std" value="$(arg prediction_max_std)"/>
    <param name="person_radius" value="$(arg person_radius)"/>
    <remap from="projected_map" to="$(arg map)"/>
    <remap from="tracks" to="$(arg tracks)"/>
    <remap from="mavros/state" to="$(arg mavros)/state"/>
    <remap from="mavros/extended_state" to="$(arg mavros)/extended_state"/>
    <remap from="mavros/local_position/pose" to="$(arg mavros)/local_position/pose"/>
    <remap from="mavros/home_position/home" to="$(arg mavros)/home_position/home"/>
    <remap from="mavros/setpoint_position/local" to="$(arg setpoint_topic)"/>
    <remap from="mavros/set_mode" to="$(arg set_mode_service)"/>
  </node>
</launch>
