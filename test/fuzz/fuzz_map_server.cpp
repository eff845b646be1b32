// map_server maps (YAML + PGM), as `eval --truth` and floor-plan import read them. The input
// is the YAML, a line "--8<--", then the image's bytes; the YAML's `image:` names
// fuzz_map.pgm, the file the image is written to.
#include <cstring>

#include "fuzz_util.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/world/floorplan_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  const std::string cut = "\n--8<--\n";
  const size_t at = all.find(cut);
  const std::string yaml = at == std::string::npos ? all : all.substr(0, at);
  const std::string image = at == std::string::npos ? std::string() : all.substr(at + cut.size());
  const std::string dir = sonar_nn::fuzz::scratchPath("_map");
  std::string mkdir = "mkdir -p " + dir;
  static bool made = std::system(mkdir.c_str()) == 0;
  (void)made;
  std::ofstream(dir + "/map.yaml", std::ios::binary | std::ios::trunc) << yaml;
  std::ofstream(dir + "/fuzz_map.pgm", std::ios::binary | std::ios::trunc) << image;
  sonar_nn::fuzz::expectClearError([&] {
    const sonar_nn::LoadedMap map = sonar_nn::loadMapServer(dir + "/map.yaml");
    // A map that loads is also imported as a floor plan, as `sonar_nn plant --floorplan` does,
    // when it is small enough to do so quickly.
    if (static_cast<size_t>(map.cells.width) * map.cells.height <= 200 * 200) {
      sonar_nn::importFloorplan(map, sonar_nn::Surface{0.0}, "fuzz");
    }
  });
  return 0;
}
