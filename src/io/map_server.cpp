#include "sonar_nn_mapping/io/map_server.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"

namespace sonar_nn {
namespace {

double requiredNumber(const YAML::Node& root, const std::string& key, const std::string& file) {
  const YAML::Node n = root[key];
  if (!n) throw InputError(file + ": missing required field '" + key + "'");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) throw YAML::Exception(n.Mark(), "not finite");
    return v;
  } catch (const YAML::Exception&) {
    throw InputError(file + ":" + std::to_string(n.Mark().line + 1) + ": " + key + ": '" +
                     (n.IsScalar() ? n.Scalar() : std::string("(not a scalar)")) + "' is not a number");
  }
}

}  // namespace

LoadedMap loadMapServer(const std::string& yaml_path) {
  const std::string text = readTextFile(yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(yaml_path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(yaml_path + ": expected a map_server YAML mapping (image, resolution, origin, ...)");

  LoadedMap out;
  MapServerMeta& meta = out.meta;
  if (!root["image"] || !root["image"].IsScalar()) throw InputError(yaml_path + ": missing required field 'image'");
  meta.image = root["image"].Scalar();
  meta.resolution_m = requiredNumber(root, "resolution", yaml_path);
  if (meta.resolution_m <= 0.0) throw InputError(yaml_path + ": resolution: must be > 0");
  const YAML::Node origin = root["origin"];
  if (!origin || !origin.IsSequence() || origin.size() != 3) {
    throw InputError(yaml_path + ": origin: expected [x, y, yaw]");
  }
  try {
    meta.origin = Vec2(origin[0].as<double>(), origin[1].as<double>());
    meta.origin_yaw_rad = origin[2].as<double>();
    if (!std::isfinite(meta.origin.x()) || !std::isfinite(meta.origin.y()) || !std::isfinite(meta.origin_yaw_rad)) {
      throw YAML::Exception(origin.Mark(), "not finite");
    }
  } catch (const YAML::Exception&) {
    throw InputError(yaml_path + ":" + std::to_string(origin.Mark().line + 1) + ": origin: values must be finite numbers");
  }
  if (std::abs(meta.origin_yaw_rad) > 1e-9) {
    throw InputError(yaml_path + ": origin: a non-zero yaw is not supported");
  }
  meta.negate = root["negate"] ? requiredNumber(root, "negate", yaml_path) != 0.0 : false;
  meta.occupied_thresh = root["occupied_thresh"] ? requiredNumber(root, "occupied_thresh", yaml_path) : 0.65;
  meta.free_thresh = root["free_thresh"] ? requiredNumber(root, "free_thresh", yaml_path) : 0.196;
  if (!(meta.free_thresh >= 0.0 && meta.free_thresh < meta.occupied_thresh && meta.occupied_thresh <= 1.0)) {
    throw InputError(yaml_path + ": free_thresh and occupied_thresh must satisfy 0 <= free_thresh < occupied_thresh <= 1");
  }
  if (root["mode"] && (!root["mode"].IsScalar() || root["mode"].Scalar() != "trinary")) {
    throw InputError(yaml_path + ": mode: only 'trinary' maps are supported");
  }

  const std::filesystem::path image_path =
      std::filesystem::path(meta.image).is_absolute()
          ? std::filesystem::path(meta.image)
          : std::filesystem::path(parentDirectory(yaml_path)) / meta.image;
  if (!std::filesystem::exists(image_path)) {
    throw InputError(yaml_path + ": image: " + image_path.string() + ": no such file");
  }
  const cv::Mat image = cv::imread(image_path.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw InputError(image_path.string() + ": not a readable PGM or PNG image");

  out.cells.width = image.cols;
  out.cells.height = image.rows;
  out.cells.resolution_m = meta.resolution_m;
  out.cells.origin = meta.origin;
  out.cells.cells.assign(static_cast<size_t>(image.cols) * image.rows, MapCell::kUnknown);
  out.occupancy_probability.width = image.cols;
  out.occupancy_probability.height = image.rows;
  out.occupancy_probability.resolution_m = meta.resolution_m;
  out.occupancy_probability.origin = meta.origin;
  out.occupancy_probability.cells.assign(out.cells.cells.size(), 0.5);
  for (int row = 0; row < image.rows; ++row) {
    const int iy = image.rows - 1 - row;
    for (int ix = 0; ix < image.cols; ++ix) {
      const double v = image.at<std::uint8_t>(row, ix);
      const double p = meta.negate ? v / 255.0 : (255.0 - v) / 255.0;
      out.occupancy_probability.at(ix, iy) = p;
      MapCell cell = MapCell::kUnknown;
      if (p > meta.occupied_thresh) cell = MapCell::kOccupied;
      else if (p < meta.free_thresh) cell = MapCell::kFree;
      out.cells.at(ix, iy) = cell;
    }
  }
  return out;
}

void writeMapServer(const std::string& yaml_path, const Raster<std::uint8_t>& grey, MapServerMeta meta) {
  const std::filesystem::path yaml(yaml_path);
  const std::filesystem::path pgm = std::filesystem::path(yaml).replace_extension(".pgm");
  meta.image = pgm.filename().string();

  std::ostringstream image;
  image << "P5\n# sonar_nn_mapping map\n" << grey.width << " " << grey.height << "\n255\n";
  for (int iy = grey.height - 1; iy >= 0; --iy) {
    for (int ix = 0; ix < grey.width; ++ix) image.put(static_cast<char>(grey.at(ix, iy)));
  }
  writeFileAtomically(pgm.string(), image.str());

  std::ostringstream y;
  y.precision(10);
  y << "image: " << meta.image << "\n"
    << "resolution: " << meta.resolution_m << "\n"
    << "origin: [" << meta.origin.x() << ", " << meta.origin.y() << ", " << meta.origin_yaw_rad << "]\n"
    << "negate: " << (meta.negate ? 1 : 0) << "\n"
    << "occupied_thresh: " << meta.occupied_thresh << "\n"
    << "free_thresh: " << meta.free_thresh << "\n";
  writeFileAtomically(yaml_path, y.str());
}

Raster<std::uint8_t> truthToGrey(const TruthGrid& truth) {
  return truth.transformed<std::uint8_t>([](TruthCell c) -> std::uint8_t {
    return c == TruthCell::kOcc ? 0 : c == TruthCell::kFree ? 254 : 205;
  });
}

TruthGrid loadTruth(const std::string& yaml_path) {
  return loadMapServer(yaml_path).cells.transformed<TruthCell>([](MapCell c) {
    return c == MapCell::kOccupied ? TruthCell::kOcc : c == MapCell::kFree ? TruthCell::kFree : TruthCell::kOut;
  });
}

Plant importFloorplanFile(const std::string& yaml_path, const Surface& surface,
                          const FloorplanImportOptions& options) {
  const LoadedMap map = loadMapServer(yaml_path);
  return importFloorplan(map, surface, std::filesystem::path(yaml_path).stem().string(), options);
}

}  // namespace sonar_nn
