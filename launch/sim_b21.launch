<launch>
  <!-- A simulated B21 in a plant, mapped live by mapper_node. -->
  <arg name="plant" default="plant2" doc="a preset name or a plant.yaml path"/>
  <arg name="rate" default="1.0" doc="simulation time acceleration"/>
  <arg name="model" default="mlp" doc="a sensor model that needs no plant: mlp, mrpt, mrpt-tuned, rsl or cone"/>
  <arg name="robot_config" default="" doc="robot file; empty: the shipped params/b21.yaml, found as sonar_nn finds it"/>
  <arg name="nn_model" default="" doc="network file; empty: the shipped params/b21_mlp.yaml, found as sonar_nn finds it"/>
  <arg name="trajectory" default="auto"/>
  <arg name="truth_path_file" default=""/>
  <arg name="rviz" default="false"/>

  <node pkg="sonar_nn_mapping" type="sim_node" name="sim_node" output="screen" required="false">
    <param name="plant" value="$(arg plant)"/>
    <param name="robot_config" value="$(arg robot_config)"/>
    <param name="trajectory" value="$(arg trajectory)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="truth_path_file" value="$(arg truth_path_file)"/>
  </node>

  <node pkg="sonar_nn_mapping" type="mapper_node" name="mapper_node" output="screen">
    <!-- Live mode: every mode parameter set here. -->
    <param name="rawlog_file" value=""/>
    <param name="robot_config" value="$(arg robot_config)"/>
    <param name="model" value="$(arg model)"/>
    <param name="nn_model" value="$(arg nn_model)"/>
    <rosparam param="range_topics">[sonar]</rosparam>
    <rosparam param="sonar_cloud_topics">[]</rosparam>
    <param name="map_update_interval" value="1.0"/>
    <param name="publish_local_map" value="true"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find sonar_nn_mapping)/launch/sonar_nn.rviz"/>
</launch>
