// What every fuzz harness shares: the input as a file (the parsers read files, as users give
// them), and the rule that a clear error (InputError, exit status 2 on the command line) is a
// correct answer while any other exception escaping is a bug (it would reach the user as an
// unexplained failure), reported to libFuzzer by aborting.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn::fuzz {

/// A scratch path of this process (reused by every input), with the given ending.
inline std::string scratchPath(const std::string& ending) {
  return "/tmp/sonar_nn_fuzz_" + std::to_string(::getpid()) + ending;
}

inline std::string writeScratch(const std::string& ending, const uint8_t* data, size_t size) {
  const std::string path = scratchPath(ending);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs `parse`: returns normally on success or on InputError, aborts on anything else.
template <typename F>
void expectClearError(F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unclear error (not an InputError): %s\n", e.what());
    std::abort();
  }
}

}  // namespace sonar_nn::fuzz
