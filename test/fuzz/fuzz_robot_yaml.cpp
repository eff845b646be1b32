// Robot configs (params/b21.yaml and the like).
#include "fuzz_util.h"
#include "sonar_nn_mapping/sensor/robot_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sonar_nn::fuzz::expectClearError([&] { sonar_nn::parseRobotConfig(text, "fuzz.yaml"); });
  return 0;
}
