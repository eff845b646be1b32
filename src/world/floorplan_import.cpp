#include "sonar_nn_mapping/world/floorplan_import.h"

#include <algorithm>
#include <cmath>
#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/world/ground_truth.h"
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

// The map's occupied pixels as a mask, image rows top-down as OpenCV expects. Unknown
// regions that the outside's unknown does not reach (the inside of a pillar or box in a
// laser map, an enclosed unexplored pocket) are solid too.
cv::Mat solidMask(const Raster<MapCell>& cells) {
  cv::Mat occupied(cells.height, cells.width, CV_8UC1, cv::Scalar(0));
  cv::Mat unknown(cells.height, cells.width, CV_8UC1, cv::Scalar(0));
  for (int iy = 0; iy < cells.height; ++iy) {
    for (int ix = 0; ix < cells.width; ++ix) {
      const int row = cells.height - 1 - iy;
      if (cells.at(ix, iy) == MapCell::kOccupied) occupied.at<std::uint8_t>(row, ix) = 255;
      if (cells.at(ix, iy) == MapCell::kUnknown) unknown.at<std::uint8_t>(row, ix) = 255;
    }
  }
  cv::Mat labels;
  const int n = cv::connectedComponents(unknown, labels, 4);
  std::vector<char> outside(n, 0);
  for (int row = 0; row < labels.rows; ++row) {
    for (int col = 0; col < labels.cols; ++col) {
      const bool border = row == 0 || col == 0 || row == labels.rows - 1 || col == labels.cols - 1;
      if (border) outside[labels.at<int>(row, col)] = 1;
    }
  }
  for (int row = 0; row < labels.rows; ++row) {
    for (int col = 0; col < labels.cols; ++col) {
      const int l = labels.at<int>(row, col);
      if (l > 0 && !outside[l]) occupied.at<std::uint8_t>(row, col) = 255;
    }
  }
  return occupied;
}

// Drops occupied blobs smaller than `speckle_px` across.
void dropSpeckle(cv::Mat& occupied, double speckle_px) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(occupied, labels, stats, centroids, 8);
  for (int l = 1; l < n; ++l) {
    const int extent = std::max(stats.at<int>(l, cv::CC_STAT_WIDTH), stats.at<int>(l, cv::CC_STAT_HEIGHT));
    if (extent < speckle_px) occupied.setTo(0, labels == l);
  }
}

void closeGaps(cv::Mat& occupied, int close_px) {
  if (close_px < 1) return;
  // An odd, centred kernel: an even one shifts the result by a pixel.
  const int size = 2 * ((close_px + 1) / 2) + 1;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(size, size));
  cv::morphologyEx(occupied, occupied, cv::MORPH_CLOSE, kernel);
}

// Enclosed regions holding no free pixel are solid (the inside of an obstacle): fills them,
// so that only faces that can be seen become walls.
void fillEnclosedNonFree(cv::Mat& occupied, const Raster<MapCell>& cells) {
  cv::Mat labels;
  const cv::Mat open_space = occupied == 0;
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
}

// Turns one traced outline into straight walls: simplified, each piece refitted to the
// outline points by least squares, consecutive pieces joined where their lines meet. The
// result is a closed ring; pieces shorter than `min_wall_m` are left out of it.
class OutlineTracer {
 public:
  OutlineTracer(const Raster<MapCell>& cells, const FloorplanImportOptions& options)
      : cells_(cells), options_(options), eps_px_(std::max(0.7, options.simplify_tolerance_m / cells.resolution_m)) {}

  std::vector<Vec2> ring(const std::vector<cv::Point>& contour) const {
    std::vector<Vec2> vertices;
    if (contour.size() < 2) return vertices;
    // Small blobs (pillars, bins) are mostly curved: simplify them more finely.
    const cv::Rect extent = cv::boundingRect(contour);
    const double blob_eps_px = std::min(eps_px_, std::max(0.7, 0.1 * std::max(extent.width, extent.height)));
    std::vector<cv::Point> simplified;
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
    if (idx.size() < 2) return vertices;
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
      if (vertices.empty() || (a - vertices.back()).norm() >= options_.min_wall_m) vertices.push_back(a);
    }
    if (vertices.size() > 1 && (vertices.front() - vertices.back()).norm() < options_.min_wall_m) vertices.pop_back();
    return vertices;
  }

 private:
  Vec2 toWorld(const cv::Point& px) const {
    const double res = cells_.resolution_m;
    return Vec2(cells_.origin.x() + (px.x + 0.5) * res, cells_.origin.y() + (cells_.height - px.y - 0.5) * res);
  }

  const Raster<MapCell>& cells_;
  const FloorplanImportOptions& options_;
  double eps_px_;
};

// The walls along a closed ring, skipping any already present.
void addRingWalls(const std::vector<Vec2>& ring, const Surface& surface, std::vector<Wall>& walls) {
  const size_t m = ring.size();
  if (m < 2) return;
  for (size_t i = 0; i < (m == 2 ? 1 : m); ++i) {
    const Wall w{ring[i], ring[(i + 1) % m], surface};
    if (std::none_of(walls.begin(), walls.end(), [&](const Wall& o) { return sameWall(o, w); })) walls.push_back(w);
  }
}

// An occupied blob: its outer outline and the outlines of the open space it encloses.
struct Blob {
  std::vector<cv::Point> outer;
  std::vector<std::vector<cv::Point>> holes;
  double area_px = 0.0;  ///< occupied pixels
};

std::vector<Blob> traceBlobs(const cv::Mat& occupied) {
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(occupied, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  std::vector<Blob> blobs;
  std::vector<int> blob_of(contours.size(), -1);
  for (size_t i = 0; i < contours.size(); ++i) {
    if (hierarchy[i][3] >= 0) continue;  // a hole: handled with its parent
    blob_of[i] = static_cast<int>(blobs.size());
    blobs.push_back(Blob{contours[i], {}, 0.0});
  }
  for (size_t i = 0; i < contours.size(); ++i) {
    const int parent = hierarchy[i][3];
    if (parent >= 0 && blob_of[parent] >= 0) blobs[blob_of[parent]].holes.push_back(contours[i]);
  }
  // Pixel areas, from the 8-connected components the outlines were traced on.
  cv::Mat labels;
  cv::connectedComponents(occupied, labels, 8);
  std::vector<double> area;
  for (int row = 0; row < labels.rows; ++row) {
    for (int col = 0; col < labels.cols; ++col) {
      const int l = labels.at<int>(row, col);
      if (l >= static_cast<int>(area.size())) area.resize(l + 1, 0.0);
      area[l] += 1.0;
    }
  }
  for (auto& b : blobs) {
    const cv::Point p = b.outer.front();
    b.area_px = area[labels.at<int>(p.y, p.x)];
  }
  return blobs;
}

// Mean thickness of a blob in pixels: its area over half its outlines' length (a line one
// pixel wide is 1, a wall three pixels wide about 3).
double thicknessPx(const Blob& blob) {
  double length = static_cast<double>(blob.outer.size());
  for (const auto& h : blob.holes) length += static_cast<double>(h.size());
  return blob.area_px / std::max(1.0, length / 2.0);
}

}  // namespace

Plant importFloorplan(const LoadedMap& map, const Surface& surface, const std::string& name,
                      const FloorplanImportOptions& options) {
  const auto& cells = map.cells;
  const double res = cells.resolution_m;
  cv::Mat occupied = solidMask(cells);
  // Drop speckle first (before closing can join it into larger blobs), then close gaps.
  dropSpeckle(occupied, options.speckle_m / res);
  closeGaps(occupied, static_cast<int>(std::round(options.gap_close_m / res)));
  fillEnclosedNonFree(occupied, cells);

  // A blob a pixel wide is a thin wall: its faces coincide. A thicker one is material with
  // two faces: a hole-free one (a box, a pillar) is a solid polygon; one enclosing open
  // space (the building's walls around its rooms) gives walls on every face and a solid
  // region between them.
  constexpr double kThickPx = 1.5;
  const OutlineTracer tracer(cells, options);
  Plant plant;
  std::vector<Wall> walls;
  for (const Blob& blob : traceBlobs(occupied)) {
    const std::vector<Vec2> outer = tracer.ring(blob.outer);
    const bool thick = thicknessPx(blob) >= kThickPx;
    if (blob.holes.empty()) {
      if (thick && outer.size() >= 3) {
        plant.polygons.push_back(PolygonObstacle{outer, surface});
      } else {
        addRingWalls(outer, surface, walls);
      }
      continue;
    }
    SolidRegion solid;
    solid.outline = outer;
    addRingWalls(outer, surface, walls);
    for (const auto& hole_contour : blob.holes) {
      std::vector<Vec2> hole = tracer.ring(hole_contour);
      addRingWalls(hole, surface, walls);
      if (hole.size() >= 3) solid.holes.push_back(std::move(hole));
    }
    if (thick && solid.outline.size() >= 3) plant.solids.push_back(std::move(solid));
  }
  if (walls.empty() && plant.polygons.empty()) {
    throw InputError(name + ": no occupied cells remain after cleaning: no wall to import");
  }
  plant.name = name;
  plant.walls = mergeCollinearWalls(walls);
  plant.description = "Imported floor plan (" + std::to_string(plant.walls.size()) + " walls, " +
                      std::to_string(plant.polygons.size()) + " solid obstacles)";
  return plant;
}

void placeStartInOpenSpace(Plant& plant, const TruthGrid& truth) {
  constexpr double kSearchStep_m = 0.1;  // candidate positions on a 10 cm lattice
  double best = -1.0;
  Vec2 best_p = Vec2::Zero();
  const int step = std::max(1, static_cast<int>(kSearchStep_m / truth.resolution_m));
  for (int iy = 0; iy < truth.height; iy += step) {
    for (int ix = 0; ix < truth.width; ix += step) {
      if (truth.at(ix, iy) != TruthCell::kFree) continue;
      const Vec2 p = truth.cellCentre(ix, iy);
      const double d = distanceToNearestSurface(plant, p);
      if (d > best) {
        best = d;
        best_p = p;
      }
    }
  }
  if (best > 0.0) plant.start = Pose2{best_p.x(), best_p.y(), 0.0};
}

}  // namespace sonar_nn
