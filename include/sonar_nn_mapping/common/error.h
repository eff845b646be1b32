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

/// A recording (rawlog, bag) that could be opened but is damaged from record `record` on: the
/// records before it were read (and visited) normally. The message names the file, the
/// record and why; a caller keeps the partial result only by choosing to catch this.
class DamagedInputError : public InputError {
 public:
  DamagedInputError(const std::string& what, size_t record) : InputError(what), record(record) {}
  size_t record;
};

}  // namespace sonar_nn
