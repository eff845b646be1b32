#include "sonar_nn_mapping/sensor/robot_config.h"

#include <cmath>
#include <set>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/yaml_fields.h"

namespace sonar_nn {
namespace {

constexpr double kDeg = M_PI / 180.0;

double positive(const YamlFields& f, const YAML::Node& map, const std::string& key, const std::string& field) {
  const YAML::Node n = f.required(map, key, field);
  const double v = f.number(n, field + "." + key);
  if (!(v > 0.0)) f.fail(n, field + "." + key, "must be > 0");
  return v;
}

void parseSonars(const YamlFields& f, const YAML::Node& root, RobotConfig& cfg) {
  if (root["ring"] && root["sensors"]) f.fail(root["sensors"], "sensors", "give either ring or sensors, not both");
  if (const YAML::Node ring = root["ring"]) {
    f.checkKeys(ring, "ring", {"count", "radius", "first_angle_deg", "step_deg"});
    const long long count = f.integer(f.required(ring, "count", "ring"), "ring.count");
    if (count < 1 || count > 256) f.fail(ring["count"], "ring.count", "must be in [1, 256]");
    const double radius = positive(f, ring, "radius", "ring");
    const double first = f.numberOr(ring, "first_angle_deg", "ring", 0.0) * kDeg;
    const double step = f.numberOr(ring, "step_deg", "ring", 360.0 / count) * kDeg;
    for (int i = 0; i < count; ++i) {
      const double a = first + i * step;
      cfg.sonars.push_back(SonarMount{i, radius * std::cos(a), radius * std::sin(a), a});
    }
  } else if (const YAML::Node list = root["sensors"]) {
    if (!list.IsSequence() || list.size() == 0) f.fail(list, "sensors", "expected a non-empty list");
    std::set<int> ids;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string field = indexedField("sensors", i);
      f.checkKeys(list[i], field, {"id", "x", "y", "yaw_deg"});
      SonarMount m;
      m.id = static_cast<int>(f.integer(f.required(list[i], "id", field), field + ".id"));
      m.x_m = f.number(f.required(list[i], "x", field), field + ".x");
      m.y_m = f.number(f.required(list[i], "y", field), field + ".y");
      m.yaw_rad = f.number(f.required(list[i], "yaw_deg", field), field + ".yaw_deg") * kDeg;
      if (!ids.insert(m.id).second) f.fail(list[i]["id"], field + ".id", "sensor id " + std::to_string(m.id) + " is used twice");
      cfg.sonars.push_back(m);
    }
  } else {
    f.fail(root, "", "missing required key 'ring' or 'sensors' (the sonar layout)");
  }
}

void parseBeam(const YamlFields& f, const YAML::Node& b, BeamModel& beam) {
  f.checkKeys(b, "beam", {"main_lobe_half_angle_deg", "side_lobe_half_angle_deg", "side_lobe_max_range",
                          "plane_visibility_deg", "corner_visibility_deg", "edge_visibility_deg",
                          "diffuse_max_incidence_deg", "max_bounces"});
  beam.main_lobe_half_angle_rad = positive(f, b, "main_lobe_half_angle_deg", "beam") * kDeg;
  beam.side_lobe_half_angle_rad = f.numberOr(b, "side_lobe_half_angle_deg", "beam", 0.0) * kDeg;
  beam.side_lobe_max_range_m = f.numberOr(b, "side_lobe_max_range", "beam", 0.0);
  beam.plane_visibility_rad = positive(f, b, "plane_visibility_deg", "beam") * kDeg;
  beam.corner_visibility_rad = positive(f, b, "corner_visibility_deg", "beam") * kDeg;
  beam.edge_visibility_rad = positive(f, b, "edge_visibility_deg", "beam") * kDeg;
  beam.diffuse_max_incidence_rad = positive(f, b, "diffuse_max_incidence_deg", "beam") * kDeg;
  beam.max_bounces = static_cast<int>(f.integer(f.required(b, "max_bounces", "beam"), "beam.max_bounces"));
  if (beam.main_lobe_half_angle_rad >= M_PI / 2) f.fail(b["main_lobe_half_angle_deg"], "beam.main_lobe_half_angle_deg", "must be < 90");
  if (beam.side_lobe_half_angle_rad != 0.0 && beam.side_lobe_half_angle_rad < beam.main_lobe_half_angle_rad) {
    f.fail(b["side_lobe_half_angle_deg"], "beam.side_lobe_half_angle_deg", "must be 0 (none) or at least the main lobe's");
  }
  if (beam.max_bounces < 0 || beam.max_bounces > 10) f.fail(b["max_bounces"], "beam.max_bounces", "must be in [0, 10]");
}

}  // namespace

RobotConfig parseRobotConfig(const std::string& yaml_text, const std::string& source_name) {
  const YamlFields f(source_name);
  const YAML::Node root = f.loadRoot(yaml_text);
  f.checkKeys(root, "", {"name", "description", "robot_radius", "clearing_radius", "ring", "sensors", "beam", "range", "firing", "motion"});
  RobotConfig cfg;
  cfg.source = source_name;
  cfg.name = f.text(f.required(root, "name", ""), "name");
  cfg.robot_radius_m = positive(f, root, "robot_radius", "");
  if (root["clearing_radius"]) {
    cfg.clearing_radius_m = positive(f, root, "clearing_radius", "");
    if (cfg.clearing_radius_m > cfg.robot_radius_m) f.fail(root["clearing_radius"], "clearing_radius", "must not exceed robot_radius");
  }
  parseSonars(f, root, cfg);
  parseBeam(f, f.required(root, "beam", ""), cfg.beam);

  const YAML::Node r = f.required(root, "range", "");
  f.checkKeys(r, "range", {"min", "max", "noise_sd", "noise_fraction"});
  cfg.range.min_m = f.number(f.required(r, "min", "range"), "range.min");
  cfg.range.max_m = positive(f, r, "max", "range");
  cfg.range.noise_sd_m = f.number(f.required(r, "noise_sd", "range"), "range.noise_sd");
  cfg.range.noise_fraction = f.number(f.required(r, "noise_fraction", "range"), "range.noise_fraction");
  if (cfg.range.min_m < 0.0) f.fail(r["min"], "range.min", "must be >= 0");
  if (cfg.range.min_m >= cfg.range.max_m) f.fail(r["min"], "range.min", "must be less than range.max");
  if (cfg.range.noise_sd_m < 0.0 || cfg.range.noise_fraction < 0.0) f.fail(r, "range", "noise must be >= 0");

  const YAML::Node fire = f.required(root, "firing", "");
  f.checkKeys(fire, "firing", {"bank_count", "ring_rate_hz"});
  cfg.firing.ring_rate_hz = positive(f, fire, "ring_rate_hz", "firing");
  const long long banks = f.integer(f.required(fire, "bank_count", "firing"), "firing.bank_count");
  if (banks < 1 || banks > static_cast<long long>(cfg.sonars.size())) {
    f.fail(fire["bank_count"], "firing.bank_count", "must be between 1 and the number of sonars");
  }
  cfg.firing.banks.assign(static_cast<size_t>(banks), {});
  for (size_t i = 0; i < cfg.sonars.size(); ++i) cfg.firing.banks[i % banks].push_back(static_cast<int>(i));

  if (const YAML::Node m = root["motion"]) {
    f.checkKeys(m, "motion", {"speed", "turn_rate", "clearance_margin"});
    cfg.motion.speed_mps = m["speed"] ? positive(f, m, "speed", "motion") : cfg.motion.speed_mps;
    cfg.motion.turn_rate_radps = m["turn_rate"] ? positive(f, m, "turn_rate", "motion") : cfg.motion.turn_rate_radps;
    cfg.motion.clearance_margin_m = f.numberOr(m, "clearance_margin", "motion", cfg.motion.clearance_margin_m);
  }
  return cfg;
}

RobotConfig loadRobotConfig(const std::string& path) { return parseRobotConfig(readTextFile(path), path); }

Pose2 sonarWorldPose(const Pose2& robot, const SonarMount& mount) {
  const double c = std::cos(robot.phi), s = std::sin(robot.phi);
  return Pose2{robot.x + c * mount.x_m - s * mount.y_m, robot.y + s * mount.x_m + c * mount.y_m,
               wrapPi(robot.phi + mount.yaw_rad)};
}

bool sonarsCover(const Vec2& point, const RobotConfig& robot) {
  const double bearing = std::atan2(point.y(), point.x());
  for (const auto& m : robot.sonars) {
    if (std::abs(wrapPi(bearing - m.yaw_rad)) <= robot.beam.main_lobe_half_angle_rad) return true;
  }
  return false;
}

double bearingCoverage(const RobotConfig& robot) {
  int covered = 0;
  for (int degree = 0; degree < 360; ++degree) {
    const double bearing = degree * M_PI / 180.0;
    covered += sonarsCover(Vec2(std::cos(bearing), std::sin(bearing)), robot) ? 1 : 0;
  }
  return covered / 360.0;
}

}  // namespace sonar_nn
