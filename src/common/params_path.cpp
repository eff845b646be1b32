#include "sonar_nn_mapping/common/params_path.h"

#include <cstdlib>
#include <filesystem>
#include <vector>

namespace sonar_nn {

std::string shippedParamsFile(const std::string& name) {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (const char* dir = std::getenv("SONAR_NN_PARAMS_DIR")) candidates.emplace_back(fs::path(dir) / name);
  const fs::path source = fs::path(SONAR_NN_SOURCE_PARAMS_DIR) / name;
  candidates.push_back(source);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // <prefix>/lib/sonar_nn_mapping/<exe> -> <prefix>/share/sonar_nn_mapping/params
    candidates.push_back(exe.parent_path().parent_path().parent_path() / "share" / "sonar_nn_mapping" / "params" / name);
  }
  for (const auto& c : candidates) {
    if (fs::exists(c, ec)) return c.string();
  }
  return source.string();
}

std::string givenOrShipped(const std::string& given, const std::string& name) {
  if (given.empty()) return shippedParamsFile(name);
  std::error_code ec;
  if (given.find('/') == std::string::npos && !std::filesystem::exists(given, ec)) {
    const std::string shipped = shippedParamsFile(given);
    if (std::filesystem::exists(shipped, ec)) return shipped;
  }
  return given;
}

std::string shippedNetworkFor(const std::string& robot_name) {
  std::error_code ec;
  const std::string own = shippedParamsFile(robot_name + "_mlp.yaml");
  return std::filesystem::exists(own, ec) ? own : shippedParamsFile(kShippedNetworkFile);
}

}  // namespace sonar_nn
