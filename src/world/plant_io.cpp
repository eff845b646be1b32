#include "sonar_nn_mapping/world/plant_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/yaml_fields.h"

namespace sonar_nn {
namespace {

constexpr double kMinWallLength_m = 1e-3;

// Adds surface parsing to the shared field reader.
class Context : public YamlFields {
 public:
  using YamlFields::YamlFields;
  Surface surface(const YAML::Node& map, const std::string& field) const {
    const YAML::Node n = map["surface"];
    if (!n) return Surface{};
    if (!n.IsScalar()) fail(n, field + ".surface", "expected smooth, rough or a number in [0, 1]");
    try {
      return parseSurface(n.Scalar(), "");
    } catch (const InputError& e) {
      fail(n, field + ".surface", e.what());
    }
  }
};

std::string indexed(const std::string& list, size_t i) { return indexedField(list, i); }

void parseWalls(const Context& ctx, const YAML::Node& list, Plant& plant) {
  if (!list.IsSequence()) ctx.fail(list, "walls", "expected a list");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node w = list[i];
    const std::string field = indexed("walls", i);
    ctx.checkKeys(w, field, {"from", "to", "points", "surface"});
    const Surface surface = ctx.surface(w, field);
    std::vector<Vec2> chain;
    if (w["points"]) {
      if (w["from"] || w["to"]) ctx.fail(w, field, "give either from/to or points, not both");
      const YAML::Node pts = w["points"];
      if (!pts.IsSequence() || pts.size() < 2) {
        ctx.fail(pts, field + ".points", "expected a list of at least two points");
      }
      for (size_t k = 0; k < pts.size(); ++k) chain.push_back(ctx.point(pts[k], indexed(field + ".points", k)));
    } else {
      chain.push_back(ctx.point(ctx.required(w, "from", field), field + ".from"));
      chain.push_back(ctx.point(ctx.required(w, "to", field), field + ".to"));
    }
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      Wall wall{chain[k], chain[k + 1], surface};
      if (wall.length() < kMinWallLength_m) {
        ctx.fail(w, field, "zero-length wall (its two ends coincide)");
      }
      plant.walls.push_back(wall);
    }
  }
}

void parseCylinders(const Context& ctx, const YAML::Node& list, Plant& plant) {
  if (!list.IsSequence()) ctx.fail(list, "cylinders", "expected a list");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node c = list[i];
    const std::string field = indexed("cylinders", i);
    ctx.checkKeys(c, field, {"centre", "radius", "surface"});
    Cylinder cyl;
    cyl.centre = ctx.point(ctx.required(c, "centre", field), field + ".centre");
    cyl.radius_m = ctx.number(ctx.required(c, "radius", field), field + ".radius");
    if (cyl.radius_m <= 0.0) ctx.fail(c["radius"], field + ".radius", "must be > 0");
    cyl.surface = ctx.surface(c, field);
    plant.cylinders.push_back(cyl);
  }
}

// A closed ring of vertices written with its first point repeated as the last.
std::vector<Vec2> parseRing(const Context& ctx, const YAML::Node& pts, const std::string& field) {
  if (!pts.IsSequence()) ctx.fail(pts, field, "expected a list of points");
  std::vector<Vec2> vertices;
  for (size_t k = 0; k < pts.size(); ++k) vertices.push_back(ctx.point(pts[k], indexed(field, k)));
  if (vertices.size() < 4 || (vertices.front() - vertices.back()).norm() > kMinWallLength_m) {
    ctx.fail(pts, field, "open polygon: list at least three vertices and repeat the first as the last point");
  }
  vertices.pop_back();
  for (size_t k = 0; k < vertices.size(); ++k) {
    if ((vertices[k] - vertices[(k + 1) % vertices.size()]).norm() < kMinWallLength_m) {
      ctx.fail(pts[k], indexed(field, k), "zero-length side (repeated vertex)");
    }
  }
  return vertices;
}

void parsePolygons(const Context& ctx, const YAML::Node& list, Plant& plant) {
  if (!list.IsSequence()) ctx.fail(list, "polygons", "expected a list");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node p = list[i];
    const std::string field = indexed("polygons", i);
    ctx.checkKeys(p, field, {"points", "surface"});
    std::vector<Vec2> vertices = parseRing(ctx, ctx.required(p, "points", field), field + ".points");
    plant.polygons.push_back(PolygonObstacle{std::move(vertices), ctx.surface(p, field)});
  }
}

void parseSolids(const Context& ctx, const YAML::Node& list, Plant& plant) {
  if (!list.IsSequence()) ctx.fail(list, "solids", "expected a list");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node s = list[i];
    const std::string field = indexed("solids", i);
    ctx.checkKeys(s, field, {"outline", "holes"});
    SolidRegion solid;
    solid.outline = parseRing(ctx, ctx.required(s, "outline", field), field + ".outline");
    if (const YAML::Node holes = s["holes"]) {
      if (!holes.IsSequence()) ctx.fail(holes, field + ".holes", "expected a list of closed point lists");
      for (size_t k = 0; k < holes.size(); ++k) {
        solid.holes.push_back(parseRing(ctx, holes[k], indexed(field + ".holes", k)));
      }
    }
    plant.solids.push_back(std::move(solid));
  }
}

YAML::Node flowPoint(const Vec2& p) {
  YAML::Node n;
  n.SetStyle(YAML::EmitterStyle::Flow);
  n.push_back(p.x());
  n.push_back(p.y());
  return n;
}

YAML::Node closedRing(const std::vector<Vec2>& vertices) {
  YAML::Node n;
  n.SetStyle(YAML::EmitterStyle::Flow);
  for (const auto& v : vertices) n.push_back(flowPoint(v));
  n.push_back(flowPoint(vertices.front()));
  return n;
}

}  // namespace

Surface parseSurface(const std::string& text, const std::string& where) {
  const std::string prefix = where.empty() ? "" : where + ": ";
  if (text == "smooth") return Surface{Surface::kSmooth};
  if (text == "rough") return Surface{Surface::kRough};
  const std::optional<double> v = parseFiniteNumber(text);
  if (!v) throw InputError(prefix + "'" + text + "' is not a surface: use smooth, rough or a roughness in [0, 1]");
  if (!(*v >= 0.0 && *v <= 1.0)) throw InputError(prefix + "roughness " + text + " is outside [0, 1]");
  return Surface{*v};
}

std::string surfaceToString(const Surface& surface) {
  if (surface.roughness == Surface::kSmooth) return "smooth";
  if (surface.roughness == Surface::kRough) return "rough";
  std::ostringstream s;
  s.precision(17);
  s << surface.roughness;
  return s.str();
}

Plant parsePlantYaml(const std::string& yaml_text, const std::string& source_name) {
  const Context ctx(source_name);
  const YAML::Node root = ctx.loadRoot(yaml_text);
  ctx.checkKeys(root, "", {"name", "description", "walls", "cylinders", "polygons", "solids", "start", "waypoints", "doorways"});

  Plant plant;
  if (root["name"]) plant.name = ctx.text(root["name"], "name");
  if (root["description"]) plant.description = ctx.text(root["description"], "description");
  if (root["walls"]) parseWalls(ctx, root["walls"], plant);
  if (root["cylinders"]) parseCylinders(ctx, root["cylinders"], plant);
  if (root["polygons"]) parsePolygons(ctx, root["polygons"], plant);
  if (root["solids"]) parseSolids(ctx, root["solids"], plant);
  if (plant.walls.empty() && plant.polygons.empty() && plant.cylinders.empty()) {
    throw InputError(source_name + ": the plant has no walls or obstacles");
  }
  if (const YAML::Node s = root["start"]) {
    if (!s.IsSequence() || s.size() != 3) ctx.fail(s, "start", "expected a pose [x, y, phi]");
    plant.start = Pose2{ctx.number(s[0], "start[0]"), ctx.number(s[1], "start[1]"), ctx.number(s[2], "start[2]")};
  }
  if (const YAML::Node wp = root["waypoints"]) {
    if (!wp.IsSequence()) ctx.fail(wp, "waypoints", "expected a list of points");
    for (size_t k = 0; k < wp.size(); ++k) plant.waypoints.push_back(ctx.point(wp[k], indexed("waypoints", k)));
  }
  if (const YAML::Node list = root["doorways"]) {
    if (!list.IsSequence()) ctx.fail(list, "doorways", "expected a list");
    std::set<std::string> names;
    for (size_t i = 0; i < list.size(); ++i) {
      const YAML::Node d = list[i];
      const std::string field = indexed("doorways", i);
      ctx.checkKeys(d, field, {"name", "from", "to"});
      Doorway door;
      door.name = d["name"] ? ctx.text(d["name"], field + ".name") : "doorway " + std::to_string(i + 1);
      door.a = ctx.point(ctx.required(d, "from", field), field + ".from");
      door.b = ctx.point(ctx.required(d, "to", field), field + ".to");
      if (door.width() < kMinWallLength_m) ctx.fail(d, field, "zero-width doorway (its two ends coincide)");
      if (!names.insert(door.name).second) ctx.fail(d, field + ".name", "'" + door.name + "' names two doorways");
      plant.doorways.push_back(door);
    }
  }
  return plant;
}

Plant loadPlant(const std::string& path) { return parsePlantYaml(readTextFile(path), path); }

std::string plantToYaml(const Plant& plant) {
  YAML::Node root;
  root["name"] = plant.name;
  if (!plant.description.empty()) root["description"] = plant.description;
  for (const auto& w : plant.walls) {
    YAML::Node n;
    n.SetStyle(YAML::EmitterStyle::Flow);
    n["from"] = flowPoint(w.a);
    n["to"] = flowPoint(w.b);
    n["surface"] = surfaceToString(w.surface);
    root["walls"].push_back(n);
  }
  for (const auto& c : plant.cylinders) {
    YAML::Node n;
    n.SetStyle(YAML::EmitterStyle::Flow);
    n["centre"] = flowPoint(c.centre);
    n["radius"] = c.radius_m;
    n["surface"] = surfaceToString(c.surface);
    root["cylinders"].push_back(n);
  }
  for (const auto& p : plant.polygons) {
    YAML::Node n;
    n.SetStyle(YAML::EmitterStyle::Flow);
    n["points"] = closedRing(p.vertices);
    n["surface"] = surfaceToString(p.surface);
    root["polygons"].push_back(n);
  }
  for (const auto& solid : plant.solids) {
    YAML::Node n;
    n["outline"] = closedRing(solid.outline);
    for (const auto& hole : solid.holes) n["holes"].push_back(closedRing(hole));
    root["solids"].push_back(n);
  }
  if (plant.start) {
    YAML::Node s;
    s.SetStyle(YAML::EmitterStyle::Flow);
    s.push_back(plant.start->x);
    s.push_back(plant.start->y);
    s.push_back(plant.start->phi);
    root["start"] = s;
  }
  for (const auto& p : plant.waypoints) root["waypoints"].push_back(flowPoint(p));
  for (const auto& d : plant.doorways) {
    YAML::Node n;
    n.SetStyle(YAML::EmitterStyle::Flow);
    n["name"] = d.name;
    n["from"] = flowPoint(d.a);
    n["to"] = flowPoint(d.b);
    root["doorways"].push_back(n);
  }

  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("sonar_nn_mapping plant: metres and radians; surface is smooth, rough or a roughness in [0, 1]");
  out << YAML::Newline << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace sonar_nn
