#include "sonar_nn_mapping/mapping/map_export.h"

#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/serialization/CArchive.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <unistd.h>

#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/io/picture.h"

namespace sonar_nn {

Raster<double> occupancyRaster(const mrpt::maps::COccupancyGridMap2D& grid) {
  Raster<double> r;
  r.width = static_cast<int>(grid.getSizeX());
  r.height = static_cast<int>(grid.getSizeY());
  r.resolution_m = grid.getResolution();
  r.origin = Vec2(grid.getXMin(), grid.getYMin());
  r.cells.resize(static_cast<size_t>(r.width) * r.height);
  for (int iy = 0; iy < r.height; ++iy)
    for (int ix = 0; ix < r.width; ++ix) r.at(ix, iy) = 1.0 - grid.getCell(ix, iy);
  return r;
}

Raster<std::uint8_t> occupancyToGrey(const Raster<double>& p_occ) {
  return p_occ.transformed<std::uint8_t>(
      [](double p) { return static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - std::clamp(p, 0.0, 1.0)))); });
}

void writeMapFiles(const std::string& dir, const mrpt::maps::COccupancyGridMap2D& grid) {
  const Raster<std::uint8_t> grey = occupancyToGrey(occupancyRaster(grid));
  cv::Mat png(grey.height, grey.width, CV_8UC1);
  for (int iy = 0; iy < grey.height; ++iy)
    for (int ix = 0; ix < grey.width; ++ix) png.at<std::uint8_t>(grey.height - 1 - iy, ix) = grey.at(ix, iy);
  writePng(dir + "/map.png", png);

  MapServerMeta meta;
  meta.resolution_m = grey.resolution_m;
  meta.origin = grey.origin;
  meta.occupied_thresh = 0.65;
  meta.free_thresh = 0.35;
  writeMapServer(dir + "/map.yaml", grey, meta);

  const std::string path = dir + "/map.gridmap.gz";
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    mrpt::io::CFileGZOutputStream out;
    if (!out.open(tmp)) throw std::runtime_error(path + ": cannot be opened for writing");
    const mrpt::maps::COccupancyGridMap2D plain(grid);  // the base class: readable without the plugin
    mrpt::serialization::archiveFrom(out) << plain;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot be written: " + ec.message());
  }
}

}  // namespace sonar_nn
