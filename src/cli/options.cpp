#include "options.h"

#include <cmath>
#include <sstream>

#include <filesystem>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/params_path.h"

namespace sonar_nn::cli {

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::vector<double> parseNumberList(const std::string& text, const std::string& option) {
  std::vector<double> values;
  for (const auto& item : splitList(text)) {
    const std::optional<double> v = parseFiniteNumber(item);
    if (!v) throw InputError(option + ": '" + item + "' is not a number");
    values.push_back(*v);
  }
  return values;
}

std::vector<double> parseNumbers(const std::string& text, size_t count, const std::string& option) {
  const std::vector<double> values = parseNumberList(text, option);
  if (values.size() != count) {
    throw InputError(option + ": expected " + std::to_string(count) + " comma-separated numbers, got '" + text + "'");
  }
  return values;
}

std::vector<long long> parseWholeNumberList(const std::string& text, const std::string& option) {
  std::vector<long long> out;
  for (double v : parseNumberList(text, option)) {
    if (v != std::floor(v)) throw InputError(option + ": '" + std::to_string(v) + "' is not a whole number");
    out.push_back(static_cast<long long>(v));
  }
  return out;
}

std::string readerNotice(const std::string& written, const std::string& shipped_name, const std::string& what) {
  namespace fs = std::filesystem;
  const std::string shipped = shippedParamsFile(shipped_name);
  std::error_code ec;
  if (fs::weakly_canonical(written, ec) == fs::weakly_canonical(shipped, ec)) {
    return "note: " + written + " is the shipped file that " + what + " reads by default: the previous one is replaced\n";
  }
  return "note: " + what + " still reads " + shipped + " by default; pass this file explicitly to use it "
         "(or put it in a directory named by SONAR_NN_PARAMS_DIR as " + shipped_name + ")\n";
}

}  // namespace sonar_nn::cli
