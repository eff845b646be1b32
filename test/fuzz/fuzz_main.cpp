// A libFuzzer executable for the harness SONAR_NN_FUZZ_HARNESS names (see harnesses.h and
// ros_harnesses.h).
#include "harnesses.h"
#ifdef SONAR_NN_FUZZ_ROS
#include "ros_harnesses.h"
#endif

#include <cstdlib>

// One libFuzzer entry point per executable: SONAR_NN_FUZZ_HARNESS names the harness.
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
#ifdef SONAR_NN_FUZZ_ROS
  const bool ok = sonar_nn::fuzz::runHarnessWithRos(SONAR_NN_FUZZ_HARNESS, input);
#else
  const bool ok = sonar_nn::fuzz::runHarness(SONAR_NN_FUZZ_HARNESS, input);
#endif
  if (!ok) std::abort();
  return 0;
}
