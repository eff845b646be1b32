<launch>
  <!-- A real B21 with ROS's rflex driver: sonar as sensor_msgs/PointCloud on sonar_cloud_body
       (frame body, the ring turning with the upper body) and sonar_cloud_base (frame base);
       odometry as TF odom -> base -> body. Each cloud point is assigned to the robot config's
       sonar whose mount and axis it lies on (mounts in the cloud's own frame, body). Robots publishing sensor_msgs/Range instead: driver:=range, set
       range_topics and leave sonar_cloud_topics empty. Replaying a bag: use_sim_time:=true
       and rosbag play FILE.bag with its clock option. -->
  <arg name="sonar_cloud_topics" default="[sonar_cloud_body]" doc="YAML list of PointCloud topics"/>
  <arg name="range_topics" default="[]" doc="YAML list of Range topics"/>
  <arg name="driver" default="rflex" doc="range, rflex or rosaria: how the sonar is published"/>
  <arg name="base_frame" default="base" doc="the robot's base frame (Range input); rflex clouds use their own frame (body)"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="model" default="mlp"/>
  <arg name="robot_config" default="" doc="robot file; empty: the shipped params/b21.yaml, found as sonar_nn finds it"/>
  <arg name="nn_model" default="" doc="network file; empty: the shipped params/b21_mlp.yaml, found as sonar_nn finds it"/>
  <arg name="use_sim_time" default="false" doc="true when the input is `rosbag play --clock FILE.bag`"/>
  <arg name="map_size" default="40.0"/>
  <arg name="publish_local_map" default="false"/>
  <arg name="correct_odometry" default="false" doc="correct odometry from the sonar and publish map -> odom (REP 105); the map then in frame map"/>
  <arg name="pose_graph" default="false" doc="with correct_odometry: by the sub-map pose graph (map --pose-graph) instead of the ring-by-ring matcher"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>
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
    <param name="driver" value="$(arg driver)"/>
    <param name="map_size" value="$(arg map_size)"/>
    <param name="publish_local_map" value="$(arg publish_local_map)"/>
    <param name="correct_odometry" value="$(arg correct_odometry)"/>
    <param name="pose_graph" value="$(arg pose_graph)"/>
  </node>
</launch>
