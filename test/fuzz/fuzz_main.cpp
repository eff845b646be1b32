// A libFuzzer executable for the harness SONAR_NN_FUZZ_HARNESS names (see harnesses.h).
#include "harnesses.h"
