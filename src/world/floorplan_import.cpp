#include "sonar_nn_mapping/world/floorplan_import.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "sonar_nn_mapping/io/error.h"
#include "sonar_nn_mapping/world/presets.h"

namespace sonar_nn {
namespace {

// A line fitted to outline points: a point on it and its unit direction.
struct FittedLine {
  Vec2 point;
  Vec2 dir;
  Vec2 project(const Vec2& p) const { return point + dir * (p - point).dot(dir); }
};

FittedLine fitLine(const std::vector<Vec2>& pts) {
  Vec2 mean = Vec2::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  return FittedLine{mean, eig.eigenvectors().col(1).normalized()};
}

// Where two consecutive fitted lines meet; the mean of the projections when they are
// nearly parallel.
Vec2 joint(const FittedLine& l1, const FittedLine& l2, const Vec2& vertex) {
  const double cross = l1.dir.x() * l2.dir.y() - l1.dir.y() * l2.dir.x();
  if (std::abs(cross) < std::sin(20.0 * M_PI / 180.0)) return (l1.project(vertex) + l2.project(vertex)) / 2.0;
  const Vec2 d = l2.point - l1.point;
  const double t = (d.x() * l2.dir.y() - d.y() * l2.dir.x()) / cross;
  const Vec2 p = l1.point + t * l1.dir;
  // Guard against a far-away intersection of almost parallel lines.
  return (p - vertex).norm() < 0.5 ? p : (l1.project(vertex) + l2.project(vertex)) / 2.0;
}

bool sameWall(const Wall& a, const Wall& b) {
  constexpr double kTol = 1e-6;
  return ((a.a - b.a).norm() < kTol && (a.b - b.b).norm() < kTol) ||
         ((a.a - b.b).norm() < kTol && (a.b - b.a).norm() < kTol);
}

}  // namespace

Plant importFloorplan(const LoadedMap& map, const Surface& surface, const std::string& name,
                      const FloorplanImportOptions& options) {
  const auto& cells = map.cells;
  const double res = cells.resolution_m;
  // Image rows top-down, as OpenCV expects.
  cv::Mat occupied(cells.height, cells.width, CV_8UC1, cv::Scalar(0));
  for (int iy = 0; iy < cells.height; ++iy) {
    for (int ix = 0; ix < cells.width; ++ix) {
      if (cells.at(ix, iy) == MapCell::kOccupied) occupied.at<std::uint8_t>(cells.height - 1 - iy, ix) = 255;
    }
  }

  // Drop speckle first (before closing can join it into larger blobs), then close gaps.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(occupied, labels, stats, centroids, 8);
  const double speckle_px = options.speckle_m / res;
  for (int l = 1; l < n; ++l) {
    const int extent = std::max(stats.at<int>(l, cv::CC_STAT_WIDTH), stats.at<int>(l, cv::CC_STAT_HEIGHT));
    if (extent < speckle_px) occupied.setTo(0, labels == l);
  }
  const int close_px = static_cast<int>(std::round(options.gap_close_m / res));
  if (close_px >= 1) {
    // An odd, centred kernel: an even one shifts the result by a pixel.
    const int size = 2 * ((close_px + 1) / 2) + 1;
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(size, size));
    cv::morphologyEx(occupied, occupied, cv::MORPH_CLOSE, kernel);
  }
  // Enclosed regions holding no free pixel are solid (the inside of an obstacle): fill them,
  // so that only faces that can be seen become walls.
  cv::Mat open_space = occupied == 0;
  const int regions = cv::connectedComponents(open_space, labels, 4);
  std::vector<char> solid(regions, 1);
  solid[0] = 0;
  for (int row = 0; row < labels.rows; ++row) {
    for (int col = 0; col < labels.cols; ++col) {
      const int l = labels.at<int>(row, col);
      const bool border = row == 0 || col == 0 || row == labels.rows - 1 || col == labels.cols - 1;
      if (border || cells.at(col, cells.height - 1 - row) == MapCell::kFree) solid[l] = 0;
    }
  }
  for (int row = 0; row < labels.rows; ++row) {
    for (int col = 0; col < labels.cols; ++col) {
      if (solid[labels.at<int>(row, col)]) occupied.at<std::uint8_t>(row, col) = 255;
    }
  }

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(occupied, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  auto toWorld = [&](const cv::Point& px) {
    return Vec2(cells.origin.x() + (px.x + 0.5) * res, cells.origin.y() + (cells.height - px.y - 0.5) * res);
  };

  std::vector<Wall> walls;
  const double eps_px = std::max(0.7, options.simplify_tolerance_m / res);
  for (const auto& contour : contours) {
    if (contour.size() < 2) continue;
    // Simplify: indices of the kept vertices along the closed outline.
    std::vector<cv::Point> simplified;
    // Small blobs (pillars, bins) are mostly curved: simplify them more finely.
    const cv::Rect extent = cv::boundingRect(contour);
    const double blob_eps_px = std::min(eps_px, std::max(0.7, 0.1 * std::max(extent.width, extent.height)));
    cv::approxPolyDP(contour, simplified, blob_eps_px, true);
    // approxPolyDP keeps a subset of the outline's points but may start elsewhere: find
    // each kept point's place on the outline and walk them in outline order.
    std::vector<size_t> idx;
    for (const auto& v : simplified) {
      const auto it = std::find(contour.begin(), contour.end(), v);
      if (it != contour.end()) idx.push_back(static_cast<size_t>(it - contour.begin()));
    }
    std::sort(idx.begin(), idx.end());
    idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
    if (idx.size() < 2) continue;
    // Fit a line to the outline points of each piece.
    const size_t m = idx.size();
    std::vector<FittedLine> lines;
    for (size_t i = 0; i < m; ++i) {
      const size_t from = idx[i], to = idx[(i + 1) % m];
      std::vector<Vec2> pts;
      for (size_t k = from;; k = (k + 1) % contour.size()) {
        pts.push_back(toWorld(contour[k]));
        if (k == to) break;
      }
      lines.push_back(fitLine(pts));
    }
    for (size_t i = 0; i < m; ++i) {
      const Vec2 a = joint(lines[(i + m - 1) % m], lines[i], toWorld(contour[idx[i]]));
      const Vec2 b = joint(lines[i], lines[(i + 1) % m], toWorld(contour[idx[(i + 1) % m]]));
      Wall w{a, b, surface};
      if (w.length() < options.min_wall_m) continue;
      if (std::none_of(walls.begin(), walls.end(), [&](const Wall& o) { return sameWall(o, w); })) walls.push_back(w);
    }
  }
  if (walls.empty()) throw InputError(name + ": no occupied cells remain after cleaning: no wall to import");

  Plant plant;
  plant.name = name;
  plant.description = "Imported floor plan (" + std::to_string(walls.size()) + " walls)";
  plant.walls = mergeCollinearWalls(walls);
  return plant;
}

Plant importFloorplanFile(const std::string& yaml_path, const Surface& surface,
                          const FloorplanImportOptions& options) {
  const LoadedMap map = loadMapServer(yaml_path);
  return importFloorplan(map, surface, std::filesystem::path(yaml_path).stem().string(), options);
}

}  // namespace sonar_nn
