<launch>
  <!-- Validate a grid, cloud or image topic with the package's conversions; see docs/nodes/message_validator.md. -->
  <arg name="kind" default="grid" doc="grid | cloud | image"/>
  <arg name="input" default="/projected_map" doc="topic to check"/>
  <arg name="name" default="message_validator"/>
  <node pkg="safety_pipeline" type="message_validator" name="$(arg name)" output="screen">
    <rosparam command="load" file="$(find safety_pipeline)/config/message_validator.yaml"/>
    <param name="kind" value="$(arg kind)"/>
    <remap from="~input" to="$(arg input)"/>
  </node>
</launch>
