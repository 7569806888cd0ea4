<launch>
  <!-- The simulated flight controller and the MAVROS-compatible bridge (docs/nodes: vehicle_emulator,
       mavros_bridge). emulator:=false and fcu_url:=... points the bridge at a real PX4 (SITL or
       hardware); bridge:=false leaves /mavros to a real MAVROS. -->
  <arg name="emulator" default="true" doc="run the PX4-like vehicle emulator"/>
  <arg name="bridge" default="true" doc="run mavros_bridge as /mavros (false: a real MAVROS provides it)"/>
  <arg name="gcs_port" default="14540" doc="UDP port of the bridge (MAVROS's side of PX4 SITL)"/>
  <arg name="vehicle_port" default="14557" doc="UDP port of the emulator (PX4 SITL's onboard port)"/>
  <arg name="fcu_url" default="udp://:$(arg gcs_port)@127.0.0.1:$(arg vehicle_port)" doc="the bridge's link, MAVROS syntax"/>
  <arg name="link_url" default="udp://127.0.0.1:$(arg vehicle_port)@127.0.0.1:$(arg gcs_port)" doc="the emulator's link"/>
  <arg name="rate" default="50.0" doc="emulator steps and telemetry per second of ROS time"/>
  <arg name="takeoff_altitude" default="2.5" doc="m, AUTO.TAKEOFF height (MIS_TAKEOFF_ALT)"/>
  <arg name="land_speed" default="0.7" doc="m/s, AUTO.LAND descent (MPC_LAND_SPEED)"/>
  <arg name="max_speed_xy" default="5.0" doc="m/s"/>
  <arg name="tilt" default="true" doc="roll/pitch follow the horizontal acceleration"/>
  <arg name="conn_timeout" default="1.5" doc="s without FCU messages -> connected false"/>
  <arg name="max_setpoint_distance" default="1000.0" doc="m, the bridge refuses setpoints farther from the vehicle"/>
  <arg name="signing_key" default="" doc="MAVLink 2 signing key of the link (64 hex digits or a passphrase), for both nodes; empty: off"/>
  <arg name="frame_id" default="map"/>
  <arg name="child_frame_id" default="base_link"/>
  <arg name="publish_tf" default="true" doc="the bridge's tf frame_id -> child_frame_id (false: as stock MAVROS, local_position/tf/send: false)"/>
  <arg name="output" default="screen"/>

  <node if="$(arg emulator)" pkg="safety_pipeline" type="vehicle_emulator" name="vehicle_emulator"
        output="$(arg output)">
    <rosparam command="load" file="$(find safety_pipeline)/config/vehicle_emulator.yaml"/>
    <param name="link_url" value="$(arg link_url)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="takeoff_altitude" value="$(arg takeoff_altitude)"/>
    <param name="land_speed" value="$(arg land_speed)"/>
    <param name="max_speed_xy" value="$(arg max_speed_xy)"/>
    <param name="tilt" value="$(arg tilt)"/>
    <param name="signing_key" type="str" value="$(arg signing_key)"/>
  </node>
  <node if="$(arg bridge)" pkg="safety_pipeline" type="mavros_bridge" name="mavros" output="$(arg output)">
    <rosparam command="load" file="$(find safety_pipeline)/config/mavros_bridge.yaml"/>
    <param name="fcu_url" value="$(arg fcu_url)"/>
    <param name="conn_timeout" value="$(arg conn_timeout)"/>
    <param name="max_setpoint_distance" value="$(arg max_setpoint_distance)"/>
    <param name="signing_key" type="str" value="$(arg signing_key)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="child_frame_id" value="$(arg child_frame_id)"/>
    <param name="publish_tf" value="$(arg publish_tf)"/>
  </node>
</launch>
