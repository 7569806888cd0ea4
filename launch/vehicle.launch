<launch>
  <!-- The simulated flight controller and the MAVROS-compatible bridge (docs/nodes: vehicle_emulator,
       mavros_bridge). emulator:=false and fcu_url:=... points the bridge at a real PX4 (SITL or
       hardware); bridge:=false leaves /mavros to a real MAVROS. Every parameter is in the configs
       (config/vehicle_emulator.yaml, config/mavros_bridge.yaml); the args below set the ones people
       change, each only when given. -->
  <arg name="emulator" default="true" doc="run the PX4-like vehicle emulator"/>
  <arg name="bridge" default="true" doc="run mavros_bridge as /mavros (false: a real MAVROS provides it)"/>
  <arg name="emulator_config" default="$(find safety_pipeline)/config/vehicle_emulator.yaml" doc="the emulator's parameter YAML, loaded first"/>
  <arg name="bridge_config" default="$(find safety_pipeline)/config/mavros_bridge.yaml" doc="the bridge's parameter YAML, loaded first"/>
  <arg name="gcs_port" default="14540" doc="UDP port of the bridge (MAVROS's side of PX4 SITL)"/>
  <arg name="vehicle_port" default="14557" doc="UDP port of the emulator (PX4 SITL's onboard port)"/>
  <arg name="fcu_url" default="udp://:$(arg gcs_port)@127.0.0.1:$(arg vehicle_port)" doc="the bridge's link, MAVROS syntax"/>
  <arg name="link_url" default="udp://127.0.0.1:$(arg vehicle_port)@127.0.0.1:$(arg gcs_port)" doc="the emulator's link"/>
  <arg name="rate" default="" doc="emulator steps and telemetry per second of ROS time; empty: the config's value"/>
  <arg name="takeoff_altitude" default="" doc="m, AUTO.TAKEOFF height (MIS_TAKEOFF_ALT); empty: the config's value"/>
  <arg name="land_speed" default="" doc="m/s, AUTO.LAND descent (MPC_LAND_SPEED); empty: the config's value"/>
  <arg name="max_speed_xy" default="" doc="m/s; empty: the config's value"/>
  <arg name="tilt" default="" doc="roll/pitch follow the horizontal acceleration; empty: the config's value"/>
  <arg name="conn_timeout" default="" doc="s without FCU messages -> connected false; empty: the config's value"/>
  <arg name="max_setpoint_distance" default="" doc="m, the bridge refuses setpoints farther from the vehicle; empty: the config's value"/>
  <arg name="frame_id" default="" doc="frame of the pose and home; empty: the config's value"/>
  <arg name="child_frame_id" default="" doc="child frame of the tf; empty: the config's value"/>
  <arg name="publish_tf" default="" doc="the bridge's tf frame_id -> child_frame_id (false: as stock MAVROS, local_position/tf/send: false); empty: the config's value"/>
  <arg name="signing_key" default="" doc="MAVLink 2 signing key of the link (64 hex digits or a passphrase), for both nodes; empty: the configs' value (off)"/>
  <arg name="output" default="screen"/>

  <node if="$(arg emulator)" pkg="safety_pipeline" type="vehicle_emulator" name="vehicle_emulator"
        output="$(arg output)">
    <rosparam command="load" file="$(arg emulator_config)"/>
    <param name="link_url" value="$(arg link_url)"/>
    <param name="rate" value="$(arg rate)" if="$(eval arg('rate') != '')"/>
    <param name="takeoff_altitude" value="$(arg takeoff_altitude)" if="$(eval arg('takeoff_altitude') != '')"/>
    <param name="land_speed" value="$(arg land_speed)" if="$(eval arg('land_speed') != '')"/>
    <param name="max_speed_xy" value="$(arg max_speed_xy)" if="$(eval arg('max_speed_xy') != '')"/>
    <param name="tilt" value="$(arg tilt)" if="$(eval arg('tilt') != '')"/>
    <param name="signing_key" type="str" value="$(arg signing_key)" if="$(eval arg('signing_key') != '')"/>
  </node>
  <node if="$(arg bridge)" pkg="safety_pipeline" type="mavros_bridge" name="mavros" output="$(arg output)">
    <rosparam command="load" file="$(arg bridge_config)"/>
    <param name="fcu_url" value="$(arg fcu_url)"/>
    <param name="conn_timeout" value="$(arg conn_timeout)" if="$(eval arg('conn_timeout') != '')"/>
    <param name="max_setpoint_distance" value="$(arg max_setpoint_distance)" if="$(eval arg('max_setpoint_distance') != '')"/>
    <param name="frame_id" value="$(arg frame_id)" if="$(eval arg('frame_id') != '')"/>
    <param name="child_frame_id" value="$(arg child_frame_id)" if="$(eval arg('child_frame_id') != '')"/>
    <param name="publish_tf" value="$(arg publish_tf)" if="$(eval arg('publish_tf') != '')"/>
    <param name="signing_key" type="str" value="$(arg signing_key)" if="$(eval arg('signing_key') != '')"/>
  </node>
</launch>
