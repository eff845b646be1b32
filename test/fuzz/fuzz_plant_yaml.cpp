// Plant files (plant.yaml from `sonar_nn plant`, or written by hand).
#include "fuzz_util.h"
#include "sonar_nn_mapping/world/plant_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sonar_nn::fuzz::expectClearError([&] { sonar_nn::parsePlantYaml(text, "fuzz.yaml"); });
  return 0;
}
