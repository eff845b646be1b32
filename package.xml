<?xml version="1.0"?>
<package format="3">
  <name>sonar_nn_mapping</name>
  <version>0.1.0</version>
  <description>
    Occupancy-grid mapping of indoor spaces from ultrasonic range sensors with a learned
    (multilayer perceptron) inverse sensor model, on MRPT: a sonar world simulator, the
    network and its training, an MRPT occupancy-grid map plugin, a command line and ROS nodes.
  </description>
  <maintainer email="maintainers@sonar-nn-mapping.org">sonar_nn_mapping maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>map_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>rosbag_storage</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>libmrpt-dev</depend>
  <depend>opencv</depend>
  <build_depend>cli11</build_depend>
  <build_depend>nlohmann-json</build_depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rosbag</test_depend>

  <export>
  </export>
</package>
