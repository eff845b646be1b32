// Learned model files (params/*_mlp.yaml): loaded, then used to fill one local map, since a
// file that loads must also be one the mapper can run.
#include "fuzz_util.h"
#include "sonar_nn_mapping/mapping/mlp_model.h"
#include "sonar_nn_mapping/nn/sensor_net.h"
#include "sonar_nn_mapping/sensor/robot_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const sonar_nn::RobotConfig robot = sonar_nn::loadRobotConfig(SONAR_NN_SOURCE_DIR "/params/b21.yaml");
  const std::string path = sonar_nn::fuzz::writeScratch(".yaml", data, size);
  sonar_nn::fuzz::expectClearError([&] {
    const sonar_nn::SensorNet net = sonar_nn::loadSensorNet(path);
    const sonar_nn::MlpInverseModel model(net, robot, {}, path);
    sonar_nn::SonarRing ring;
    ring.range_m.assign(robot.sonars.size(), 1.5);
    sonar_nn::LocalMap local;
    model.fillLocalMap(ring, local);
  });
  return 0;
}
