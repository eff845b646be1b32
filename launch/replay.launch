<launch>
  <!-- Replay a rawlog through mapper_node (optionally publishing Range, TF and /clock for
       rviz), then keep serving the map. -->
  <arg name="rawlog"/>
  <arg name="rate" default="0.0" doc="replay speed factor; 0 = as fast as possible"/>
  <arg name="publish_clock" default="false"/>
  <arg name="model" default="mlp"/>
  <arg name="robot_config" default="$(find sonar_nn_mapping)/params/b21.yaml"/>
  <arg name="nn_model" default="$(find sonar_nn_mapping)/params/b21_mlp.yaml"/>

  <param name="use_sim_time" value="$(arg publish_clock)"/>
  <node pkg="sonar_nn_mapping" type="mapper_node" name="mapper_node" output="screen">
    <param name="rawlog_file" value="$(arg rawlog)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <param name="model" value="$(arg model)"/>
    <param name="robot_config" value="$(arg robot_config)"/>
    <param name="nn_model" value="$(arg nn_model)"/>
  </node>
</launch>
