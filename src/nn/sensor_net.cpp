#include "sonar_nn_mapping/nn/sensor_net.h"

#include <yaml-cpp/yaml.h>

#include <cmath>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/yaml_fields.h"

namespace sonar_nn {
namespace {

constexpr const char* kFormat = "sonar_nn_mapping/sensor_net";
constexpr int kFormatVersion = 1;

YAML::Node flowList(const Eigen::Ref<const Eigen::VectorXd>& v) {
  YAML::Node n;
  n.SetStyle(YAML::EmitterStyle::Flow);
  for (Eigen::Index i = 0; i < v.size(); ++i) n.push_back(v(i));
  return n;
}

Eigen::VectorXd readVector(const YamlFields& f, const YAML::Node& node, const std::string& field, Eigen::Index size) {
  if (!node.IsSequence()) f.fail(node, field, "expected a list of numbers");
  if (static_cast<Eigen::Index>(node.size()) != size) {
    f.fail(node, field, "expected " + std::to_string(size) + " values, found " + std::to_string(node.size()));
  }
  Eigen::VectorXd v(size);
  for (Eigen::Index i = 0; i < size; ++i) v(i) = f.number(node[i], indexedField(field, i));
  return v;
}

}  // namespace

void SensorNet::checkCompatible(const RobotConfig& robot, const std::string& model_source) const {
  if (sensor_yaw_rad.size() != robot.sonars.size()) {
    throw InputError(model_source + ": the model was trained for " + std::to_string(sensor_yaw_rad.size()) +
                     " sonars, but the robot config " + robot.source + " has " + std::to_string(robot.sonars.size()));
  }
  for (size_t i = 0; i < sensor_yaw_rad.size(); ++i) {
    const double d = std::abs(std::remainder(sensor_yaw_rad[i] - robot.sonars[i].yaw_rad, 2 * M_PI));
    if (d > 0.5 * M_PI / 180) {
      throw InputError(model_source + ": sonar " + std::to_string(i) + " axis differs from the robot config " + robot.source +
                       " by " + std::to_string(d * 180 / M_PI) + " degrees");
    }
  }
}

void saveSensorNet(const std::string& path, const SensorNet& model) {
  YAML::Node root;
  root["format"] = kFormat;
  root["format_version"] = kFormatVersion;
  root["encoding"] = encodingName(model.encoding);
  root["inputs"] = "[r1, r2, r3, r4, rho, a1, a2, a3, a4]: four nearest-axis sonar ranges (m), the point's distance from the robot centre (m), its bearing relative to each sonar axis (rad)";
  YAML::Node robot;
  robot["name"] = model.robot_name;
  robot["sensor_count"] = static_cast<int>(model.sensor_yaw_rad.size());
  Eigen::VectorXd yaw_deg(model.sensor_yaw_rad.size());
  for (size_t i = 0; i < model.sensor_yaw_rad.size(); ++i) yaw_deg(i) = model.sensor_yaw_rad[i] * 180.0 / M_PI;
  robot["sensor_yaw_deg"] = flowList(yaw_deg);
  root["robot"] = robot;
  YAML::Node sizes;
  sizes.SetStyle(YAML::EmitterStyle::Flow);
  for (int s : model.net.sizes()) sizes.push_back(s);
  root["layer_sizes"] = sizes;
  root["hidden_activation"] = activationName(model.net.hiddenActivation());
  root["output_activation"] = "sigmoid";
  root["output_dead_zone"] = model.output_dead_zone;
  if (model.output_dead_zone_occupied >= 0.0) root["output_dead_zone_occupied"] = model.output_dead_zone_occupied;
  root["input_scaling"]["mean"] = flowList(model.input_mean);
  root["input_scaling"]["scale"] = flowList(model.input_scale);
  for (const auto& layer : model.net.layers()) {
    YAML::Node l;
    for (Eigen::Index r = 0; r < layer.weights.rows(); ++r) l["weights"].push_back(flowList(layer.weights.row(r).transpose()));
    l["bias"] = flowList(layer.bias);
    root["layers"].push_back(l);
  }
  for (const auto& [key, value] : model.provenance) root["provenance"][key] = value;

  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("sonar_nn_mapping learned inverse sensor model: P(occupied) = MLP((features - mean) / scale)");
  out << YAML::Newline << root;
  writeFileAtomically(path, std::string(out.c_str()) + "\n");
}

SensorNet loadSensorNet(const std::string& path) {
  const YamlFields f(path);
  const YAML::Node root = f.loadRoot(readTextFile(path));
  f.checkKeys(root, "", {"format", "format_version", "encoding", "inputs", "robot", "layer_sizes", "hidden_activation",
                         "output_activation", "output_dead_zone", "output_dead_zone_occupied", "input_scaling", "layers", "provenance"});
  if (f.text(f.required(root, "format", ""), "format") != kFormat) f.fail(root["format"], "format", std::string("expected ") + kFormat);
  if (f.integer(f.required(root, "format_version", ""), "format_version") != kFormatVersion) {
    f.fail(root["format_version"], "format_version", "unsupported version");
  }
  SensorNet m;
  try {
    m.encoding = parseEncoding(f.text(f.required(root, "encoding", ""), "encoding"));
  } catch (const InputError& e) {
    f.fail(root["encoding"], "encoding", e.what());
  }
  const YAML::Node robot = f.required(root, "robot", "");
  m.robot_name = f.text(f.required(robot, "name", "robot"), "robot.name");
  const long long count = f.integer(f.required(robot, "sensor_count", "robot"), "robot.sensor_count");
  const Eigen::VectorXd yaw = readVector(f, f.required(robot, "sensor_yaw_deg", "robot"), "robot.sensor_yaw_deg", count);
  for (Eigen::Index i = 0; i < yaw.size(); ++i) m.sensor_yaw_rad.push_back(yaw(i) * M_PI / 180.0);

  const YAML::Node sizes_node = f.required(root, "layer_sizes", "");
  if (!sizes_node.IsSequence() || sizes_node.size() < 2) f.fail(sizes_node, "layer_sizes", "expected at least [inputs, 1]");
  std::vector<int> sizes;
  for (size_t i = 0; i < sizes_node.size(); ++i) {
    const long long s = f.integer(sizes_node[i], indexedField("layer_sizes", i));
    if (s < 1) f.fail(sizes_node[i], indexedField("layer_sizes", i), "must be >= 1");
    sizes.push_back(static_cast<int>(s));
  }
  if (sizes.front() != kFeatureCount) {
    f.fail(sizes_node, "layer_sizes", "the first size must be the feature count " + std::to_string(kFeatureCount));
  }
  if (sizes.back() != 1) f.fail(sizes_node, "layer_sizes", "the last size must be 1 (one sigmoid output)");
  Activation hidden = Activation::kTanh;
  try {
    hidden = parseActivation(f.text(f.required(root, "hidden_activation", ""), "hidden_activation"));
  } catch (const InputError& e) {
    f.fail(root["hidden_activation"], "hidden_activation", e.what());
  }
  m.output_dead_zone = f.numberOr(root, "output_dead_zone", "output_dead_zone", 0.0);
  if (!(m.output_dead_zone >= 0.0 && m.output_dead_zone < 0.5)) f.fail(root["output_dead_zone"], "output_dead_zone", "must be in [0, 0.5)");
  if (root["output_dead_zone_occupied"]) {
    m.output_dead_zone_occupied = f.numberOr(root, "output_dead_zone_occupied", "output_dead_zone_occupied", -1.0);
    if (!(m.output_dead_zone_occupied >= 0.0 && m.output_dead_zone_occupied < 0.5)) {
      f.fail(root["output_dead_zone_occupied"], "output_dead_zone_occupied", "must be in [0, 0.5)");
    }
  }
  const YAML::Node scaling = f.required(root, "input_scaling", "");
  m.input_mean = readVector(f, f.required(scaling, "mean", "input_scaling"), "input_scaling.mean", sizes.front());
  m.input_scale = readVector(f, f.required(scaling, "scale", "input_scaling"), "input_scaling.scale", sizes.front());
  for (Eigen::Index i = 0; i < m.input_scale.size(); ++i) {
    if (!(m.input_scale(i) > 0)) f.fail(scaling["scale"], "input_scaling.scale", "values must be > 0");
  }

  const YAML::Node layers = f.required(root, "layers", "");
  if (!layers.IsSequence() || layers.size() + 1 != sizes.size()) {
    f.fail(layers, "layers", "expected " + std::to_string(sizes.size() - 1) + " layers to match layer_sizes");
  }
  std::vector<Mlp::Layer> parsed;
  for (size_t l = 0; l < layers.size(); ++l) {
    const std::string field = indexedField("layers", l);
    const YAML::Node w = f.required(layers[l], "weights", field);
    if (!w.IsSequence() || static_cast<int>(w.size()) != sizes[l + 1]) {
      f.fail(w, field + ".weights", "expected " + std::to_string(sizes[l + 1]) + " rows (layer_sizes[" + std::to_string(l + 1) + "])");
    }
    Mlp::Layer layer{Eigen::MatrixXd(sizes[l + 1], sizes[l]), Eigen::VectorXd()};
    for (int r = 0; r < sizes[l + 1]; ++r) {
      layer.weights.row(r) = readVector(f, w[r], indexedField(field + ".weights", r), sizes[l]).transpose();
    }
    layer.bias = readVector(f, f.required(layers[l], "bias", field), field + ".bias", sizes[l + 1]);
    parsed.push_back(std::move(layer));
  }
  m.net.setLayers(std::move(parsed), hidden);
  if (const YAML::Node p = root["provenance"]) {
    if (!p.IsMap()) f.fail(p, "provenance", "expected a mapping");
    for (const auto& kv : p) {
      const std::string key = f.text(kv.first, "provenance");
      m.provenance.emplace_back(key, f.text(kv.second, "provenance." + key));
    }
  }
  return m;
}

}  // namespace sonar_nn
