#include "sonar_nn_mapping/io/map_files.h"

#include <mrpt/config/CConfigFile.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/CMultiMetricMap.h>
#include <mrpt/maps/TMetricMapInitializer.h>
#include <mrpt/serialization/CArchive.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/picture.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/mapping/map_raster.h"

namespace sonar_nn {

void writeMapFiles(const std::string& dir, const mrpt::maps::COccupancyGridMap2D& grid) {
  const Raster<std::uint8_t> grey = occupancyToGrey(occupancyRaster(grid));
  cv::Mat png(grey.height, grey.width, CV_8UC1);
  for (int iy = 0; iy < grey.height; ++iy)
    for (int ix = 0; ix < grey.width; ++ix) png.at<std::uint8_t>(grey.height - 1 - iy, ix) = grey.at(ix, iy);
  writePng(dir + "/map.png", png);

  MapServerMeta meta;
  meta.resolution_m = grey.resolution_m;
  meta.origin = grey.origin;
  meta.occupied_thresh = kMapOccupiedThreshold;
  meta.free_thresh = kMapFreeThreshold;
  writeMapServer(dir + "/map.yaml", grey, meta);

  const std::string path = dir + "/map.gridmap.gz";
  replaceFileAtomically(path, [&](const std::string& tmp) {
    mrpt::io::CFileGZOutputStream out;
    if (!out.open(tmp)) throw std::runtime_error(path + ": cannot be opened for writing");
    const mrpt::maps::COccupancyGridMap2D plain(grid);  // the base class: readable without the plugin
    mrpt::serialization::archiveFrom(out) << plain;
  });
}

namespace {

// MRPT creates as many maps of a kind as its "<kind>_count" key says, one by one: a count of
// billions (a damaged file) would run for hours. No map list needs more than this many.
constexpr long kMaxMapsOfAKind = 100;

void checkMapCounts(const mrpt::config::CConfigFile& ini, const std::string& section) {
  std::vector<std::string> keys;
  ini.getAllKeys(section, keys);
  const std::string suffix = "_count";
  for (const std::string& key : keys) {
    if (key.size() <= suffix.size() || key.compare(key.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const std::string value = ini.read_string(section, key, "");
    char* end = nullptr;
    errno = 0;
    const long n = std::strtol(value.c_str(), &end, 10);
    if (value.empty() || errno != 0 || *end != '\0' || n < 0 || n > kMaxMapsOfAKind) {
      throw InputError("[" + section + "] " + key + " = '" + value.substr(0, 40) + "': must be a whole number from 0 to " +
                       std::to_string(kMaxMapsOfAKind));
    }
  }
}

}  // namespace

std::shared_ptr<SonarGridMap> loadSonarMapDefinition(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": no such file");
  std::shared_ptr<mrpt::maps::CMultiMetricMap> multi;
  try {
    mrpt::config::CConfigFile ini(path);
    checkMapCounts(ini, "map");
    mrpt::maps::TSetOfMetricMapInitializers inits;
    inits.loadFromConfigFile(ini, "map");
    multi = std::make_shared<mrpt::maps::CMultiMetricMap>(inits);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  } catch (const std::exception& e) {
    // MRPT's own parser: its message, shortened to its first line, with the file's name.
    std::string what = e.what();
    if (const auto nl = what.find('\n'); nl != std::string::npos) what.resize(nl);
    throw InputError(path + ": not a usable MRPT map definition: " + what);
  }
  for (const auto& m : multi->maps) {
    if (auto grid = std::dynamic_pointer_cast<SonarGridMap>(m)) return grid;
  }
  throw InputError(path + ": section [map] defines no mlpSonarGrid map (mlpSonarGrid_count=1)");
}

}  // namespace sonar_nn
