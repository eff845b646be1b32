// The fuzz harnesses' bodies, shared by the libFuzzer executables (test/fuzz/fuzz_*.cpp,
// built by scripts/fuzz.sh) and by fuzz_regression_test, which runs the seed corpora and every
// input a fuzzer ever crashed on (test/fuzz/regressions/NAME/) through them in the test suite.
//
// Each feeds one input to one parser, the way a user's file reaches it (the parsers read
// files). A clear error (InputError, exit status 2 on the command line) is a correct answer;
// any other exception escaping is a bug, since it would reach the user as an unexplained
// failure: the harness then returns false (and the fuzzer aborts). Crashes, leaks and
// undefined behaviour are the sanitizers' to report.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/io/map_files.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/mapping/mlp_model.h"
#include "sonar_nn_mapping/nn/sensor_net.h"
#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/world/floorplan_import.h"
#include "sonar_nn_mapping/world/plant_io.h"

namespace sonar_nn::fuzz {

/// A scratch path of this process (reused by every input), with the given ending.
inline std::string scratchPath(const std::string& ending) {
  return (std::filesystem::temp_directory_path() / ("sonar_nn_fuzz_" + std::to_string(::getpid()) + ending)).string();
}

inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// Runs `parse`: true on success or InputError, false (with the message) on anything else.
template <typename F>
bool clearErrorOnly(F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unclear error (not an InputError): %s\n", e.what());
    return false;
  }
  return true;
}

/// Plant files (plant.yaml from `sonar_nn plant`, or written by hand).
inline bool plantYaml(const std::string& input) {
  return clearErrorOnly([&] { parsePlantYaml(input, "fuzz.yaml"); });
}

/// Robot configs (params/b21.yaml and the like).
inline bool robotYaml(const std::string& input) {
  return clearErrorOnly([&] { parseRobotConfig(input, "fuzz.yaml"); });
}

/// Learned model files: loaded, then used to fill one local map, since a file that loads
/// must also be one the mapper can run.
inline bool modelYaml(const std::string& input) {
  static const RobotConfig robot = loadRobotConfig(SONAR_NN_SOURCE_DIR "/params/b21.yaml");
  const std::string path = scratchPath(".yaml");
  writeBytes(path, input);
  return clearErrorOnly([&] {
    const MlpInverseModel model(loadSensorNet(path), robot, {}, path);
    SonarRing ring;
    ring.range_m.assign(robot.sonars.size(), 1.5);
    LocalMap local;
    model.fillLocalMap(ring, local);
  });
}

/// map_server maps (YAML + PGM), as `eval --truth` and floor-plan import read them: the input
/// is the YAML, a line "--8<--", then the image's bytes, written to fuzz_map.pgm (the name the
/// seeds' `image:` gives). A map that loads is also imported as a floor plan when small.
inline bool mapServer(const std::string& input) {
  const std::string cut = "\n--8<--\n";
  const size_t at = input.find(cut);
  const std::string dir = scratchPath("_map");
  std::filesystem::create_directories(dir);
  writeBytes(dir + "/map.yaml", at == std::string::npos ? input : input.substr(0, at));
  writeBytes(dir + "/fuzz_map.pgm", at == std::string::npos ? std::string() : input.substr(at + cut.size()));
  return clearErrorOnly([&] {
    const LoadedMap map = loadMapServer(dir + "/map.yaml");
    if (static_cast<size_t>(map.cells.width) * map.cells.height <= 200 * 200) importFloorplan(map, Surface{0.0}, "fuzz");
  });
}

/// Rawlogs (gzip or plain), read record by record by our reader.
inline bool rawlog(const std::string& input) {
  const std::string path = scratchPath(".rawlog");
  writeBytes(path, input);
  return clearErrorOnly([&] {
    size_t n = 0;
    forEachRawlogObservation(path, [&](const mrpt::obs::CObservation::Ptr&) { ++n; });
  });
}

/// MRPT .ini map definitions holding an mlpSonarGrid (`sonar_nn map --config`).
inline bool mapIni(const std::string& input) {
  const std::string path = scratchPath(".ini");
  writeBytes(path, input);
  return clearErrorOnly([&] { loadSonarMapDefinition(path); });
}

/// The harness of that name (plant_yaml, robot_yaml, model_yaml, map_server, rawlog, map_ini).
inline bool runHarness(const std::string& name, const std::string& input) {
  if (name == "plant_yaml") return plantYaml(input);
  if (name == "robot_yaml") return robotYaml(input);
  if (name == "model_yaml") return modelYaml(input);
  if (name == "map_server") return mapServer(input);
  if (name == "rawlog") return rawlog(input);
  if (name == "map_ini") return mapIni(input);
  throw std::logic_error("no fuzz harness named " + name);
}

}  // namespace sonar_nn::fuzz
