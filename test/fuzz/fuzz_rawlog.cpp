// Rawlogs (gzip or plain), read record by record by our reader.
#include "fuzz_util.h"
#include "sonar_nn_mapping/io/rawlog.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = sonar_nn::fuzz::writeScratch(".rawlog", data, size);
  sonar_nn::fuzz::expectClearError([&] {
    size_t n = 0;
    sonar_nn::forEachRawlogObservation(path, [&](const mrpt::obs::CObservation::Ptr&) { ++n; });
  });
  return 0;
}
