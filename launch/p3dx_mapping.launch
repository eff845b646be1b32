<launch>
  <!-- A Pioneer 3-DX (or 2-DX, AmigoBot) through RosAria: sonar as sensor_msgs/PointCloud on
       /RosAria/sonar, every sonar's latest reading each 100 ms robot cycle, no echo as a point
       5 m out, in a frame ("sonar") that usually has no transform: its points are in the
       robot's base frame, and are taken so. Odometry: TF odom -> base_link (and /RosAria/pose).
       Many P3-DX have only the front array: robot_config:=p3dx_front.yaml.
       Live: start RosAria, then this. A recording: use_sim_time:=true, then rosbag play
       FILE.bag with its clock option; or map it offline, without ROS running, with
       sonar_nn map and its bag option (README, "Mapping a recording from your robot"). -->
  <arg name="robot_config" default="p3dx.yaml" doc="robot file: p3dx.yaml (16 sonars) or p3dx_front.yaml (front 8); a bare name is the shipped file"/>
  <arg name="nn_model" default="" doc="network file; empty: the shipped one trained for the robot (p3dx_mlp.yaml, p3dx_front_mlp.yaml)"/>
  <arg name="model" default="mlp"/>
  <arg name="sonar_cloud_topics" default="[/RosAria/sonar]" doc="YAML list of PointCloud topics"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="map_size" default="40.0"/>
  <arg name="publish_local_map" default="false"/>
  <arg name="correct_odometry" default="false" doc="correct odometry from the sonar and publish map -> odom (REP 105); the map then in frame map"/>
  <arg name="pose_graph" default="false" doc="with correct_odometry: by the sub-map pose graph (map --pose-graph) instead of the ring-by-ring matcher"/>
  <arg name="use_sim_time" default="false" doc="true when the input is `rosbag play --clock FILE.bag`"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>
  <node pkg="sonar_nn_mapping" type="mapper_node" name="mapper_node" output="screen">
    <!-- Live mode: every mode parameter set here (see b21_mapping.launch). -->
    <param name="rawlog_file" value=""/>
    <param name="robot_config" value="$(arg robot_config)"/>
    <param name="model" value="$(arg model)"/>
    <param name="nn_model" value="$(arg nn_model)"/>
    <param name="driver" value="rosaria"/>
    <rosparam param="sonar_cloud_topics" subst_value="true">$(arg sonar_cloud_topics)</rosparam>
    <rosparam param="range_topics">[]</rosparam>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="map_size" value="$(arg map_size)"/>
    <param name="publish_local_map" value="$(arg publish_local_map)"/>
    <param name="correct_odometry" value="$(arg correct_odometry)"/>
    <param name="pose_graph" value="$(arg pose_graph)"/>
  </node>
</launch>
