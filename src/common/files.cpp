#include "sonar_nn_mapping/common/files.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn {

std::string readTextFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be opened for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return buffer.str();
}

void replaceFileAtomically(const std::string& path, const std::function<void(const std::string& temporary)>& write) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot be written: " + ec.message());
  }
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  replaceFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot be opened for writing");
    out << content;
    out.flush();
    if (!out) throw std::runtime_error(path + ": write failed");
  });
}

void makeDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot create directory: " + ec.message());
}

void checkOutputDirectory(const std::string& dir, const std::string& option) {
  namespace fs = std::filesystem;
  const std::string where = option + ": " + dir + ": ";
  std::error_code ec;
  fs::path p = fs::absolute(dir.empty() ? "." : dir, ec);
  // Walk up to the nearest existing ancestor: that is where the first directory is created.
  while (!fs::exists(p, ec) && p.has_parent_path() && p.parent_path() != p) p = p.parent_path();
  if (!fs::is_directory(p, ec)) {
    throw InputError(where + (p == fs::absolute(dir, ec) ? "exists and is not a directory"
                                                         : "cannot be created: " + p.string() + " is not a directory"));
  }
  if (::access(p.c_str(), W_OK | X_OK) != 0) {
    throw InputError(where + "cannot be written: " + p.string() + " is not writable");
  }
}

void checkOutputFile(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(option + ": " + path + ": is a directory, not a file");
  checkOutputDirectory(parentDirectory(path), option);
}

std::optional<double> parseFiniteNumber(const std::string& text) {
  size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used == 0 || used != text.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::vector<double> parseNumberLine(std::string line, const std::string& where) {
  const auto hash = line.find('#');
  if (hash != std::string::npos) line.resize(hash);
  std::istringstream fields(line);
  std::vector<double> values;
  std::string token;
  while (fields >> token) {
    const std::optional<double> x = parseFiniteNumber(token);
    if (!x) throw InputError(where + ": '" + token + "' is not a number");
    values.push_back(*x);
  }
  return values;
}

std::string parentDirectory(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

}  // namespace sonar_nn
