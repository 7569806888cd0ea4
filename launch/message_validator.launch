<launch>
  <!-- Validate a grid, cloud or image topic with the package's conversions; see docs/nodes/message_validator.md. -->
  <arg name="config" default="$(find safety_pipeline)/config/message_validator.yaml" doc="parameter YAML loaded first"/>
  <arg name="kind" default="" doc="grid | cloud | image; empty: the config's value"/>
  <arg name="input" default="/projected_map" doc="topic to check"/>
  <arg name="name" default="message_validator"/>
  <node pkg="safety_pipeline" type="message_validator" name="$(arg name)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="kind" value="$(arg kind)" if="$(eval arg('kind') != '')"/>
    <remap from="~input" to="$(arg input)"/>
  </node>
</launch>
