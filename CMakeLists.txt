cmake_minimum_required(VERSION 3.16)
project(sonar_nn_mapping CXX)

# Debian's catkin needs the system Python (a pyenv python3 earlier on PATH lacks catkin_pkg).
if(NOT PYTHON_EXECUTABLE)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python used by catkin" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

option(SONAR_NN_WITH_ROS "Build the ROS 1 nodes with catkin (OFF: the core, the MRPT plugin and sonar_nn only)" ON)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CLI11 REQUIRED)
find_package(mrpt-obs REQUIRED)
find_package(mrpt-maps REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# The areas of the core, lowest first. Each is one library linked only to the areas below
# it, and the layer check below fails the build when a file includes a header of an area
# above its own.
set(SONAR_NN_AREAS common world sensor sim nn mapping eval io ros cli)

if(SONAR_NN_WITH_ROS)
  find_package(catkin REQUIRED COMPONENTS
    roscpp sensor_msgs nav_msgs map_msgs geometry_msgs rosgraph_msgs tf2 tf2_ros tf2_msgs rosbag_storage)
  catkin_package(
    INCLUDE_DIRS include
    LIBRARIES sonar_nn_common sonar_nn_world sonar_nn_sensor sonar_nn_sim sonar_nn_nn sonar_nn_mrpt_plugin
              sonar_nn_eval sonar_nn_io sonar_nn_bag
    CATKIN_DEPENDS roscpp sensor_msgs nav_msgs map_msgs geometry_msgs rosgraph_msgs tf2 tf2_ros tf2_msgs rosbag_storage
  )
else()
  # Plain CMake, no ROS package needed: the same install layout catkin uses.
  set(CATKIN_PACKAGE_LIB_DESTINATION lib)
  set(CATKIN_PACKAGE_BIN_DESTINATION lib/${PROJECT_NAME})
  set(CATKIN_PACKAGE_SHARE_DESTINATION share/${PROJECT_NAME})
  set(CATKIN_PACKAGE_INCLUDE_DESTINATION include/${PROJECT_NAME})
endif()

add_custom_target(sonar_nn_layer_check ALL
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_layers.py ${CMAKE_CURRENT_SOURCE_DIR} ${SONAR_NN_AREAS}
  COMMENT "Checking that every area includes only the areas below it")

# One shared library per area; `deps` are the areas (and libraries) below it that it uses.
function(sonar_nn_area target)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${target} SHARED ${A_SOURCES})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(${target} PUBLIC ${A_DEPS})
  set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN")
  add_dependencies(${target} sonar_nn_layer_check)
endfunction()

sonar_nn_area(sonar_nn_common
  SOURCES src/common/files.cpp src/common/params_path.cpp src/common/picture.cpp src/common/yaml_fields.cpp
  DEPS Eigen3::Eigen yaml-cpp ${OpenCV_LIBS})
target_include_directories(sonar_nn_common PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(sonar_nn_common PRIVATE SONAR_NN_SOURCE_PARAMS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/params")
sonar_nn_area(sonar_nn_world
  SOURCES src/world/plant.cpp src/world/plant_io.cpp src/world/targets.cpp src/world/presets.cpp
          src/world/ground_truth.cpp src/world/floorplan_import.cpp src/world/raycast.cpp src/world/plant_picture.cpp
  DEPS sonar_nn_common)
sonar_nn_area(sonar_nn_sensor
  SOURCES src/sensor/robot_config.cpp src/sensor/sonar_model.cpp src/sensor/reading.cpp src/sensor/sonar_identity.cpp
  DEPS sonar_nn_world)
sonar_nn_area(sonar_nn_sim
  SOURCES src/sim/trajectory.cpp src/sim/simulator.cpp
  DEPS sonar_nn_sensor)
sonar_nn_area(sonar_nn_nn
  SOURCES src/nn/mlp.cpp src/nn/features.cpp src/nn/sensor_net.cpp src/nn/training.cpp
  DEPS sonar_nn_sensor)
# The mapping area is the MRPT map plugin: loading it registers sonar_nn::SonarGridMap
# ('mlpSonarGrid'); loadable on its own (LD_PRELOAD, --plugins), it finds its areas beside it.
# The learned model's forward kernel for AVX2 + FMA and for AVX-512 (x86-64 only), chosen at
# run time when the CPU has them: each a library of its own with hidden symbols, so that
# nothing built for these instructions leaks into code that runs on every x86-64 processor.
set(SONAR_NN_SIMD_KERNELS OFF)
set(SONAR_NN_SIMD_KERNEL_LIBRARIES)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(SONAR_NN_SIMD_KERNELS ON)
  foreach(isa avx2 avx512)
    add_library(sonar_nn_kernels_${isa} SHARED src/mapping/kernels_${isa}.cpp)
    target_include_directories(sonar_nn_kernels_${isa} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(sonar_nn_kernels_${isa} PRIVATE Eigen3::Eigen)
    set_target_properties(sonar_nn_kernels_${isa} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                                                         INSTALL_RPATH "$ORIGIN")
    list(APPEND SONAR_NN_SIMD_KERNEL_LIBRARIES sonar_nn_kernels_${isa})
  endforeach()
  # -ffp-contract=off: Eq. 4's cell indices are computed with the roundings of its definition
  # (no fused multiply-adds), so that cells exactly on a line of local centres fall on the
  # same side in every build.
  target_compile_options(sonar_nn_kernels_avx2 PRIVATE -mavx2 -mfma -ffp-contract=off)
  target_compile_options(sonar_nn_kernels_avx512 PRIVATE -mavx512f -mavx2 -mfma -ffp-contract=off -Wno-maybe-uninitialized)
endif()
sonar_nn_area(sonar_nn_mrpt_plugin
  SOURCES src/mapping/kernels.cpp src/mapping/mlp_model.cpp src/mapping/cone_model.cpp src/mapping/oracle_model.cpp src/mapping/rsl_model.cpp
          src/mapping/resample.cpp src/mapping/ring_assembler.cpp src/mapping/sonar_grid_map.cpp
          src/mapping/sensor_model_registry.cpp src/mapping/map_raster.cpp src/mapping/replay.cpp
          src/mapping/pose_correction.cpp
          src/mapping/particle_filter.cpp src/mapping/pose_graph.cpp
  DEPS sonar_nn_nn mrpt::obs mrpt::maps)
if(SONAR_NN_SIMD_KERNELS)
  target_link_libraries(sonar_nn_mrpt_plugin PRIVATE ${SONAR_NN_SIMD_KERNEL_LIBRARIES})
  target_compile_definitions(sonar_nn_mrpt_plugin PRIVATE SONAR_NN_HAVE_SIMD_KERNELS=1)
endif()
sonar_nn_area(sonar_nn_eval
  SOURCES src/eval/map_score.cpp src/eval/map_picture.cpp src/eval/local_map_quality.cpp src/eval/model_comparison.cpp
          src/eval/mrpt_tuning.cpp
  DEPS sonar_nn_mrpt_plugin)
sonar_nn_area(sonar_nn_io
  SOURCES src/io/map_server.cpp src/io/rawlog.cpp src/io/map_files.cpp
  DEPS sonar_nn_eval sonar_nn_sim)

# ROS bags (rosbag_storage and tf2, no roscore): only in the ROS build; without it the
# command line says that --bag needs it.
set(SONAR_NN_LIBRARIES sonar_nn_common sonar_nn_world sonar_nn_sensor sonar_nn_sim sonar_nn_nn sonar_nn_mrpt_plugin
    sonar_nn_eval sonar_nn_io)
list(APPEND SONAR_NN_LIBRARIES ${SONAR_NN_SIMD_KERNEL_LIBRARIES})
if(SONAR_NN_WITH_ROS)
  sonar_nn_area(sonar_nn_bag
    SOURCES src/ros/bag/sonar_messages.cpp src/ros/bag/message_builders.cpp src/ros/bag/bag_reader.cpp src/ros/bag/bag_writer.cpp
    DEPS sonar_nn_io ${catkin_LIBRARIES})
  target_include_directories(sonar_nn_bag PUBLIC ${catkin_INCLUDE_DIRS})
  list(APPEND SONAR_NN_LIBRARIES sonar_nn_bag)
endif()

# ---- command line ----------------------------------------------------------------------
add_library(sonar_nn_cli STATIC
  src/cli/cli.cpp
  src/cli/options.cpp
  src/cli/plant_command.cpp
  src/cli/simulate_command.cpp
  src/cli/train_command.cpp
  src/cli/map_command.cpp
  src/cli/eval_command.cpp
  src/cli/compare_command.cpp
  src/cli/bench_command.cpp
  src/cli/bag_commands.cpp
)
target_include_directories(sonar_nn_cli PUBLIC src/cli)
target_link_libraries(sonar_nn_cli PUBLIC sonar_nn_io CLI11::CLI11 nlohmann_json::nlohmann_json)
if(SONAR_NN_WITH_ROS)
  target_link_libraries(sonar_nn_cli PUBLIC sonar_nn_bag)
  target_compile_definitions(sonar_nn_cli PUBLIC SONAR_NN_HAVE_BAG=1)
endif()
add_dependencies(sonar_nn_cli sonar_nn_layer_check)

add_executable(sonar_nn src/cli/main.cpp)
target_link_libraries(sonar_nn sonar_nn_cli)
set_target_properties(sonar_nn PROPERTIES INSTALL_RPATH "$ORIGIN/..")

install(TARGETS ${SONAR_NN_LIBRARIES} sonar_nn
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch params DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---- fuzzing (scripts/fuzz.sh) ---------------------------------------------------------
# libFuzzer harnesses for every parser of files a user gives: clang only, configured by
# scripts/fuzz.sh with AddressSanitizer and UndefinedBehaviorSanitizer on the whole build.
option(SONAR_NN_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
if(SONAR_NN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SONAR_NN_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  foreach(harness plant_yaml robot_yaml model_yaml map_server rawlog map_ini)
    add_executable(fuzz_${harness} test/fuzz/fuzz_main.cpp)
    target_link_libraries(fuzz_${harness} PRIVATE sonar_nn_io)
    target_compile_definitions(fuzz_${harness} PRIVATE SONAR_NN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                                       SONAR_NN_FUZZ_HARNESS="${harness}")
    target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # What reaches the package from ROS (sonar messages, bags): our conversion and bag reading
  # built with the sanitizers, against Debian's ROS libraries (no catkin needed).
  # Debian puts some of rosbag's headers one directory down (pluginlib/pluginlib/...).
  find_path(SONAR_NN_FUZZ_ROSBAG_INCLUDE rosbag/bag.h)
  set(SONAR_NN_FUZZ_ROS_INCLUDES ${SONAR_NN_FUZZ_ROSBAG_INCLUDE})
  foreach(header pluginlib/class_loader.hpp class_loader/multi_library_class_loader.hpp rcpputils/shared_library.hpp
                 rcutils/types.h ament_index_cpp/get_resource.hpp)
    get_filename_component(dir ${header} DIRECTORY)
    find_path(SONAR_NN_FUZZ_${dir}_INCLUDE ${header} PATH_SUFFIXES ${dir})
    list(APPEND SONAR_NN_FUZZ_ROS_INCLUDES ${SONAR_NN_FUZZ_${dir}_INCLUDE})
  endforeach()
  find_library(SONAR_NN_FUZZ_ROSBAG rosbag_storage)
  find_library(SONAR_NN_FUZZ_TF2 tf2)
  find_library(SONAR_NN_FUZZ_ROSTIME rostime)
  find_library(SONAR_NN_FUZZ_ROSSER roscpp_serialization)
  find_library(SONAR_NN_FUZZ_CPP_COMMON cpp_common)
  find_library(SONAR_NN_FUZZ_CONSOLE console_bridge)
  set(SONAR_NN_FUZZ_ROS_PARTS SONAR_NN_FUZZ_ROSBAG_INCLUDE SONAR_NN_FUZZ_pluginlib_INCLUDE SONAR_NN_FUZZ_class_loader_INCLUDE
      SONAR_NN_FUZZ_rcpputils_INCLUDE SONAR_NN_FUZZ_rcutils_INCLUDE SONAR_NN_FUZZ_ament_index_cpp_INCLUDE SONAR_NN_FUZZ_ROSBAG SONAR_NN_FUZZ_TF2 SONAR_NN_FUZZ_ROSTIME SONAR_NN_FUZZ_ROSSER SONAR_NN_FUZZ_CPP_COMMON
      SONAR_NN_FUZZ_CONSOLE)
  set(SONAR_NN_FUZZ_ROS_FOUND TRUE)
  foreach(part ${SONAR_NN_FUZZ_ROS_PARTS})
    if(NOT ${part})
      set(SONAR_NN_FUZZ_ROS_FOUND FALSE)
    endif()
  endforeach()
  if(SONAR_NN_FUZZ_ROS_FOUND)
    add_library(sonar_nn_fuzz_ros STATIC src/ros/bag/sonar_messages.cpp src/ros/bag/bag_reader.cpp)
    target_include_directories(sonar_nn_fuzz_ros SYSTEM PUBLIC ${SONAR_NN_FUZZ_ROS_INCLUDES})
    target_link_libraries(sonar_nn_fuzz_ros PUBLIC sonar_nn_io ${SONAR_NN_FUZZ_ROSBAG} ${SONAR_NN_FUZZ_TF2} ${SONAR_NN_FUZZ_ROSSER}
                          ${SONAR_NN_FUZZ_ROSTIME} ${SONAR_NN_FUZZ_CPP_COMMON} ${SONAR_NN_FUZZ_CONSOLE} boost_filesystem)
    foreach(harness sonar_messages ros_bag)
      add_executable(fuzz_${harness} test/fuzz/fuzz_main.cpp)
      target_link_libraries(fuzz_${harness} PRIVATE sonar_nn_fuzz_ros)
      target_compile_definitions(fuzz_${harness} PRIVATE SONAR_NN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                                         SONAR_NN_FUZZ_HARNESS="${harness}" SONAR_NN_FUZZ_ROS=1)
      target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
    endforeach()
  else()
    message(WARNING "ROS headers or libraries (rosbag_storage, tf2, rostime) not found: no sonar_messages and ros_bag fuzz harnesses")
  endif()
endif()

if(NOT SONAR_NN_WITH_ROS)
  return()
endif()

# ---- ROS 1 nodes: the only targets that see ROS headers ------------------------------------
add_library(sonar_nn_ros STATIC src/ros/msg_conversion.cpp src/ros/rawlog_player.cpp)
target_include_directories(sonar_nn_ros PUBLIC src/ros ${catkin_INCLUDE_DIRS})
target_link_libraries(sonar_nn_ros PUBLIC sonar_nn_bag ${catkin_LIBRARIES})
add_dependencies(sonar_nn_ros sonar_nn_layer_check)

add_executable(mapper_node src/ros/mapper_node.cpp)
target_link_libraries(mapper_node sonar_nn_ros)
add_executable(sim_node src/ros/sim_node.cpp)
target_link_libraries(sim_node sonar_nn_ros)
set_target_properties(mapper_node sim_node PROPERTIES INSTALL_RPATH "$ORIGIN/..")
install(TARGETS mapper_node sim_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- tests -----------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  set(SONAR_NN_TESTS
    plant_io
    targets
    ground_truth
    presets
    pose_correction
    floorplan_import
    plant_cli
    robot_config
    sonar_model
    simulator
    mlp
    features
    shipped_model
    mapping
    sensor_model_registry
    cli
    commands
    bag
    fuzz_regression
  )
  catkin_add_gtest(msg_conversion_test test/msg_conversion_test.cpp WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(msg_conversion_test sonar_nn_ros gtest_main)
  target_compile_definitions(msg_conversion_test PRIVATE SONAR_NN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

  add_test(NAME scripts_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/scripts_check.sh)

  find_package(rostest REQUIRED)
  add_rostest(test/ros/sim_mapping.test)
  add_rostest(test/ros/replay.test)
  add_rostest(test/ros/robustness.test)
  add_rostest(test/ros/bag_play.test)
  add_rostest(test/ros/p3dx_launch.test)
  add_rostest(test/ros/pose_correction.test)
  add_rostest(test/ros/pose_graph.test)
  add_rostest(test/ros/pose_graph_replay.test)
  foreach(name ${SONAR_NN_TESTS})
    catkin_add_gtest(${name}_test test/${name}_test.cpp
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name}_test sonar_nn_cli gtest_main)
    target_compile_definitions(${name}_test PRIVATE
      SONAR_NN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      SONAR_NN_PLUGIN_PATH="$<TARGET_FILE:sonar_nn_mrpt_plugin>"
      SONAR_NN_EXECUTABLE="$<TARGET_FILE:sonar_nn>")
    add_dependencies(${name}_test sonar_nn)
  endforeach()
endif()
