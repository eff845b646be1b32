// MRPT .ini map definitions holding an mlpSonarGrid (`sonar_nn map --config`).
#include "fuzz_util.h"
#include "sonar_nn_mapping/io/map_files.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = sonar_nn::fuzz::writeScratch(".ini", data, size);
  sonar_nn::fuzz::expectClearError([&] { sonar_nn::loadSonarMapDefinition(path); });
  return 0;
}
