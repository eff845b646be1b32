<launch>
  <!-- A real B21 with ROS's rflex driver: sonar as sensor_msgs/PointCloud on sonar_cloud_body
       (frame body, the ring turning with the upper body) and sonar_cloud_base (frame base);
       odometry as TF odom -> base. Robots publishing sensor_msgs/Range instead: set
       range_topics and leave sonar_cloud_topics empty. -->
  <arg name="sonar_cloud_topics" default="[sonar_cloud_body]" doc="YAML list of PointCloud topics"/>
  <arg name="range_topics" default="[]" doc="YAML list of Range topics"/>
  <arg name="base_frame" default="base"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="model" default="mlp"/>
  <arg name="robot_config" default="" doc="robot file; empty: the shipped params/b21.yaml, found as sonar_nn finds it"/>
  <arg name="nn_model" default="" doc="network file; empty: the shipped params/b21_mlp.yaml, found as sonar_nn finds it"/>
  <arg name="ring_radius" default="0.26"/>
  <arg name="start_angle_deg" default="0.0"/>
  <arg name="increment_deg" default="15.0"/>
  <arg name="map_size" default="40.0"/>
  <arg name="publish_local_map" default="false"/>

  <node pkg="sonar_nn_mapping" type="mapper_node" name="mapper_node" output="screen">
    <!-- Live mode: every mode parameter set here, so that nothing left on the parameter
         server by another launch file (a replay's rawlog_file) changes what runs. -->
    <param name="rawlog_file" value=""/>
    <param name="robot_config" value="$(arg robot_config)"/>
    <param name="model" value="$(arg model)"/>
    <param name="nn_model" value="$(arg nn_model)"/>
    <rosparam param="sonar_cloud_topics" subst_value="true">$(arg sonar_cloud_topics)</rosparam>
    <rosparam param="range_topics" subst_value="true">$(arg range_topics)</rosparam>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="rflex_ring_radius" value="$(arg ring_radius)"/>
    <param name="rflex_start_angle_deg" value="$(arg start_angle_deg)"/>
    <param name="rflex_increment_deg" value="$(arg increment_deg)"/>
    <param name="map_size" value="$(arg map_size)"/>
    <param name="publish_local_map" value="$(arg publish_local_map)"/>
  </node>
</launch>
