<launch>
  <!-- The simulated world: a scenario's crowd, the downward stereo camera and /clock (docs/nodes/sim_world.md).
       Every parameter is in the config (default config/sim_world.yaml); the args below set the ones
       people change, each only when given. -->
  <arg name="config" default="$(find safety_pipeline)/config/sim_world.yaml" doc="parameter YAML loaded first"/>
  <arg name="world" default="$(find safety_pipeline)/config/scenarios/small_crowd.yaml"
       doc="scenario YAML (config/scenarios/) or Gazebo SDF world"/>
  <arg name="real_time_factor" default="" doc="sim seconds per wall second; empty: the config's value"/>
  <arg name="physics_rate" default="" doc="social-force steps and /clock ticks per sim second; empty: the config's value"/>
  <arg name="people_rate" default="" doc="ground-truth people per sim second; empty: the config's value"/>
  <arg name="default_pose" default="" doc="x, y, z, yaw rendered before the first vehicle pose; empty: the config's value"/>
  <arg name="publish_camera_tf" default="" doc="false: the camera mount comes from another node (URDF, safety_pipeline.launch); empty: the config's value"/>
  <arg name="camera_convention" default="" doc="frame of the images: optical (REP 103) | body (the camera link, x forward); empty: the config's value"/>
  <arg name="pose" default="/mavros/local_position/pose" doc="vehicle pose (PoseStamped, ENU, map)"/>
  <arg name="use_sim_time" default="true" doc="every node runs on the clock of sim_world"/>
  <arg name="clock" default="$(eval 'sim' if arg('use_sim_time') else 'wall')" doc="sim (publish /clock) | wall (a camera driver on the wall clock)"/>
  <!-- Camera: empty keeps the scenario's camera section, else the authors' camera (640x480, 1.65 rad, 0.08 m, 20 Hz). -->
  <arg name="width" default=""/>
  <arg name="height" default=""/>
  <arg name="hfov" default="" doc="rad"/>
  <arg name="baseline" default="" doc="m"/>
  <arg name="camera_rate" default="" doc="Hz of sim time"/>
  <arg name="name" default="sim_world"/>
  <arg name="output" default="screen"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <node pkg="safety_pipeline" type="sim_world" name="$(arg name)" output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="world" value="$(arg world)"/>
    <param name="clock" value="$(arg clock)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)" if="$(eval arg('real_time_factor') != '')"/>
    <param name="physics_rate" value="$(arg physics_rate)" if="$(eval arg('physics_rate') != '')"/>
    <param name="people_rate" value="$(arg people_rate)" if="$(eval arg('people_rate') != '')"/>
    <rosparam param="default_pose" subst_value="true" if="$(eval arg('default_pose') != '')">$(arg default_pose)</rosparam>
    <param name="publish_camera_tf" value="$(arg publish_camera_tf)" if="$(eval arg('publish_camera_tf') != '')"/>
    <param name="camera_convention" value="$(arg camera_convention)" if="$(eval arg('camera_convention') != '')"/>
    <param name="width" value="$(arg width)" if="$(eval arg('width') != '')"/>
    <param name="height" value="$(arg height)" if="$(eval arg('height') != '')"/>
    <param name="hfov" value="$(arg hfov)" if="$(eval arg('hfov') != '')"/>
    <param name="baseline" value="$(arg baseline)" if="$(eval arg('baseline') != '')"/>
    <param name="camera_rate" value="$(arg camera_rate)" if="$(eval arg('camera_rate') != '')"/>
    <remap from="mavros/local_position/pose" to="$(arg pose)"/>
  </node>
</launch>
