<launch>
  <!-- Replay a rawlog through mapper_node (optionally publishing Range, TF and /clock for
       rviz), then keep serving the map. -->
  <arg name="rawlog"/>
  <arg name="rate" default="0.0" doc="replay speed factor; 0 = as fast as possible"/>
  <arg name="publish_clock" default="false"/>
  <arg name="model" default="mlp"/>
  <arg name="robot_config" default="" doc="robot file; empty: the shipped params/b21.yaml, found as sonar_nn finds it"/>
  <arg name="nn_model" default="" doc="network file; empty: the shipped params/b21_mlp.yaml, found as sonar_nn finds it"/>
  <arg name="publish_local_map" default="false"/>
  <arg name="correct_odometry" default="false" doc="correct odometry from the sonar and publish map -> odom (REP 105); the map then in frame map"/>
  <arg name="pose_graph" default="false" doc="with correct_odometry: by the sub-map pose graph (map --pose-graph) instead of the ring-by-ring matcher"/>

  <param name="use_sim_time" value="$(arg publish_clock)"/>
  <node pkg="sonar_nn_mapping" type="mapper_node" name="mapper_node" output="screen">
    <!-- Replay mode: every mode parameter set here (no live topics subscribed). -->
    <param name="rawlog_file" value="$(arg rawlog)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="publish_replay" value="true"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <param name="model" value="$(arg model)"/>
    <param name="robot_config" value="$(arg robot_config)"/>
    <param name="nn_model" value="$(arg nn_model)"/>
    <rosparam param="range_topics">[]</rosparam>
    <rosparam param="sonar_cloud_topics">[]</rosparam>
    <param name="publish_local_map" value="$(arg publish_local_map)"/>
    <param name="correct_odometry" value="$(arg correct_odometry)"/>
    <param name="pose_graph" value="$(arg pose_graph)"/>
  </node>
</launch>
