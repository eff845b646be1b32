// Errors raised for bad user input (files, options). Front ends report them and exit with 2.
#pragma once

#include <stdexcept>
#include <string>

namespace sonar_nn {

/// Bad input from a user: a malformed file, an inconsistent option. The message says where
/// ("plant.yaml:12: walls[3]: zero length") and what is wrong.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace sonar_nn
