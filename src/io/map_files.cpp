#include "sonar_nn_mapping/io/map_files.h"

#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/serialization/CArchive.h>

#include <opencv2/core.hpp>
#include <stdexcept>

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

}  // namespace sonar_nn
