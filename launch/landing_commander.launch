<launch>
  <!-- The landing commander: landing-zone search + landing state machine over MAVROS; see docs/nodes/landing_commander.md.
       Every parameter is in the config (default config/landing_commander.yaml); the args below set
       the ones people change, each only when given. Topics are remappable. -->
  <arg name="config" default="$(find safety_pipeline)/config/landing_commander.yaml" doc="parameter YAML loaded first"/>
  <arg name="safety_dist" default="" doc="m, safety radius around every occupied (and unknown) cell; empty: the config's value"/>
  <arg name="safety_mode" default="" doc="kernel (the paper's mean kernel, a square of side 2k+1) | clearance (Euclidean disc); empty: the config's value"/>
  <arg name="selection" default="" doc="nearest | score (distance weighed against clearance); empty: the config's value"/>
  <arg name="selection_margin" default="" doc="m beyond safety_dist a new target must be free; a chosen one stays valid within safety_dist (hysteresis); empty: the config's value"/>
  <arg name="land_to_base" default="" doc="search from home (mavros/home_position/home; the local origin until it comes) instead of the vehicle; empty: the config's value"/>
  <arg name="max_candidates" default="" doc="candidates at most per map: the stride is raised beyond (bounds the k-d tree); empty: the config's value"/>
  <arg name="max_cells" default="" doc="width x height of an acceptable grid; empty: the config's value"/>
  <arg name="approach_altitude" default="" doc="m (local frame z); empty: the config's value"/>
  <arg name="arrival_tolerance" default="" doc="m, 3-D distance to the approach setpoint that counts as arrived; empty: the config's value"/>
  <arg name="map_timeout" default="" doc="s without a valid map, or since its oldest stamp -> hold, never descend; empty: the config's value"/>
  <arg name="max_target_distance" default="" doc="m, horizontal: a target farther from the vehicle is never selected; empty: the config's value"/>
  <arg name="engage_on_offboard" default="" doc="a pilot's switch to OFFBOARD engages (the authors' behaviour); empty: the config's value"/>
  <arg name="auto_engage" default="" doc="engage as soon as the vehicle is armed and airborne; empty: the config's value"/>
  <arg name="frame_id" default="" doc="setpoint and target frame (MAVROS local frame); empty: the config's value"/>
  <arg name="pose_source" default="" doc="topic (mavros/local_position/pose) | tf (frame_id -> base_frame); empty: the config's value"/>
  <arg name="base_frame" default="" doc="the vehicle frame (pose_source: tf); empty: the config's value"/>
  <arg name="predict" default="" doc="true: the cells the tracked people may reach are obstacles too (beyond the paper); empty: the config's value"/>
  <arg name="prediction_horizon" default="" doc="s of each track's path marked (predict); empty: the config's value"/>
  <arg name="prediction_sigma" default="" doc="standard deviations of position uncertainty widening the path (predict); empty: the config's value"/>
  <arg name="prediction_max_std" default="" doc="m, cap of the position std that widens the path (predict); empty: the config's value"/>
  <arg name="person_radius" default="" doc="m, body radius around the predicted path (predict); empty: the config's value"/>
  <arg name="land_speed" default="" doc="m/s, AUTO.LAND's descent speed (PX4 MPC_LAND_SPEED), for the expected touchdown (predict); empty: the config's value"/>
  <arg name="touchdown_margin" default="" doc="s after the expected touchdown a predicted path must keep clear of the target (predict); empty: the config's value"/>
  <arg name="path_min_speed" default="" doc="m/s below which (or below prediction_sigma velocity stds) a track counts as standing (predict); empty: the config's value"/>
  <arg name="trail_memory" default="" doc="s the trail of a person seen walking stays out of the choice of targets while a candidate is left off the trails (predict); 0: no trails; empty: the config's value, 60"/>
  <arg name="tracks" default="/people_tracker/tracks" doc="input safety_pipeline/Tracks (predict)"/>
  <arg name="map" default="/projected_map" doc="input OccupancyGrid"/>
  <arg name="mavros" default="/mavros" doc="MAVROS namespace"/>
  <arg name="setpoint_topic" default="$(arg mavros)/setpoint_position/local" doc="where the setpoints go"/>
  <arg name="set_mode_service" default="$(arg mavros)/set_mode" doc="the mode service called"/>
  <arg name="name" default="landing_commander"/>
  <arg name="output" default="screen"/>
  <node pkg="safety_pipeline" type="landing_commander" name="$(arg name)" output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="safety_radius" value="$(arg safety_dist)" if="$(eval arg('safety_dist') != '')"/>
    <param name="safety_mode" value="$(arg safety_mode)" if="$(eval arg('safety_mode') != '')"/>
    <param name="selection" value="$(arg selection)" if="$(eval arg('selection') != '')"/>
    <param name="selection_margin" value="$(arg selection_margin)" if="$(eval arg('selection_margin') != '')"/>
    <param name="land_to_base" value="$(arg land_to_base)" if="$(eval arg('land_to_base') != '')"/>
    <param name="max_candidates" value="$(arg max_candidates)" if="$(eval arg('max_candidates') != '')"/>
    <param name="max_cells" value="$(arg max_cells)" if="$(eval arg('max_cells') != '')"/>
    <param name="approach_altitude" value="$(arg approach_altitude)" if="$(eval arg('approach_altitude') != '')"/>
    <param name="arrival_tolerance" value="$(arg arrival_tolerance)" if="$(eval arg('arrival_tolerance') != '')"/>
    <param name="map_timeout" value="$(arg map_timeout)" if="$(eval arg('map_timeout') != '')"/>
    <param name="max_target_distance" value="$(arg max_target_distance)" if="$(eval arg('max_target_distance') != '')"/>
    <param name="engage_on_offboard" value="$(arg engage_on_offboard)" if="$(eval arg('engage_on_offboard') != '')"/>
    <param name="auto_engage" value="$(arg auto_engage)" if="$(eval arg('auto_engage') != '')"/>
    <param name="frame_id" value="$(arg frame_id)" if="$(eval arg('frame_id') != '')"/>
    <param name="pose_source" value="$(arg pose_source)" if="$(eval arg('pose_source') != '')"/>
    <param name="base_frame" value="$(arg base_frame)" if="$(eval arg('base_frame') != '')"/>
    <param name="predict" value="$(arg predict)" if="$(eval arg('predict') != '')"/>
    <param name="prediction_horizon" value="$(arg prediction_horizon)" if="$(eval arg('prediction_horizon') != '')"/>
    <param name="prediction_sigma" value="$(arg prediction_sigma)" if="$(eval arg('prediction_sigma') != '')"/>
    <param name="prediction_max_std" value="$(arg prediction_max_std)" if="$(eval arg('prediction_max_std') != '')"/>
    <param name="person_radius" value="$(arg person_radius)" if="$(eval arg('person_radius') != '')"/>
    <param name="land_speed" value="$(arg land_speed)" if="$(eval arg('land_speed') != '')"/>
    <param name="touchdown_margin" value="$(arg touchdown_margin)" if="$(eval arg('touchdown_margin') != '')"/>
    <param name="path_min_speed" value="$(arg path_min_speed)" if="$(eval arg('path_min_speed') != '')"/>
    <param name="trail_memory" value="$(arg trail_memory)" if="$(eval arg('trail_memory') != '')"/>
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
