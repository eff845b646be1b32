// sonar_nn convert, and the bag input of map and simulate.
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/serialization/CArchive.h>

#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "bag_input.h"
#include "cli.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/sim/simulator.h"
#ifdef SONAR_NN_HAVE_BAG
#include "sonar_nn_mapping/ros/bag_reader.h"
#include "sonar_nn_mapping/ros/bag_writer.h"
#endif

namespace sonar_nn::cli {
namespace {

[[noreturn, maybe_unused]] void noBagSupport() {
  throw InputError("--bag: this sonar_nn was built without ROS (SONAR_NN_WITH_ROS=OFF); reading and writing ROS bags needs the ROS build");
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "(none)" : s;
}

struct ConvertOptions {
  BagInput bag;
  std::string robot;
  std::string out;
};

void runConvert(const ConvertOptions& o) {
  checkOutputFile(o.out, "--out");
  const RobotConfig robot = loadRobotConfig(givenOrShipped(o.robot, kShippedRobotFile));
  size_t messages = 0, written = 0, without_pose = 0, unknown = 0;
  nlohmann::json summary;
  replaceFileAtomically(o.out, [&](const std::string& tmp) {
    mrpt::io::CFileGZOutputStream out;
    if (!out.open(tmp)) throw std::runtime_error(o.out + ": cannot be opened for writing");
    auto archive = mrpt::serialization::archiveFrom(out);
    summary = streamBag(o.bag, robot,
                        [&](const mrpt::obs::CObservationOdometry::Ptr& odo, const mrpt::obs::CObservationRange::Ptr& range,
                            size_t unknown_readings) {
                          ++messages;
                          unknown += unknown_readings;
                          if (!odo) {
                            without_pose += range->sensedData.empty() ? 0 : 1;
                            return;
                          }
                          if (range->sensedData.empty()) return;
                          archive << *odo;
                          archive << *range;
                          ++written;
                        },
                        true);
  });
  std::cout << "convert: " << messages << " sonar messages; wrote " << written << " odometry + range pairs to " << o.out;
  if (without_pose) std::cout << "; " << without_pose << " messages without a pose left out";
  if (unknown) std::cout << "; " << unknown << " readings of no sonar of " << robot.name << " left out";
  std::cout << "\n";
}

}  // namespace

CLI::Option* addBagOptions(CLI::App& cmd, BagInput& in) {
  CLI::Option* bag = cmd.add_option("--bag", in.files, "ROS 1 bag(s), read in turn as one recording")->expected(1, -1);
  cmd.add_option("--driver", in.driver,
                 "How the robot publishes its sonar: range (sensor_msgs/Range per sonar, REP 117), rflex (B21/ATRV\n"
                 "PointCloud, no point for no echo), rosaria (Pioneer PointCloud, no echo 5 m out); default: from the\n"
                 "bag's topics (Range topics: range; a PointCloud under RosAria: rosaria; other PointClouds: rflex)")
      ->needs(bag);
  cmd.add_option("--sonar-topic", in.sonar_topics, "Sonar topic(s) to read (default: every topic of the driver's type)")
      ->needs(bag);
  cmd.add_option("--odom-topic", in.odom_topic,
                 "nav_msgs/Odometry topic for the poses (default: TF, or the bag's odometry topic when it has no /tf)")
      ->needs(bag);
  cmd.add_option("--odom-frame", in.odom_frame, "Odometry frame in TF")->capture_default_str()->needs(bag);
  cmd.add_option("--base-frame", in.base_frame,
                 "Frame the robot config's sonar mounts are given in (default: base_link; rflex clouds: always their own frame)")
      ->needs(bag);
  return bag;
}

#ifdef SONAR_NN_HAVE_BAG

nlohmann::json streamBag(const BagInput& in, const RobotConfig& robot, const BagVisit& visit, bool describe) {
  BagReadOptions o;
  o.files = in.files;
  if (!in.driver.empty()) o.driver = parseSonarDriver(in.driver, "--driver");
  o.sonar_topics = in.sonar_topics;
  o.odom_topic = in.odom_topic;
  o.odom_frame = in.odom_frame;
  o.base_frame = in.base_frame;
  BagReader reader(o, robot);
  const BagContents& c = reader.contents();
  if (describe) {
    std::ostringstream line;
    line << "bag: driver " << sonarDriverName(c.driver) << " (" << c.driver_reason << "); sonar topics "
              << joined(c.range_topics.empty() ? c.cloud_topics : c.range_topics) << " (" << c.sonar_messages
              << " messages, " << std::fixed << std::setprecision(1) << c.end_s - c.start_s << " s); poses from "
              << (c.odom_topic.empty() ? "TF " + c.frames.odom_frame + " -> " + (c.driver == SonarDriver::kRflex ? std::string("the cloud's frame") : c.frames.base_frame.empty() ? std::string("base_link") : c.frames.base_frame)
                                       : "odometry topic " + c.odom_topic);
    std::cout << line.str() << std::endl;
  }
  const BagPassStats s = reader.forEachObservation([&](const BagObservation& b) {
    visit(b.odometry, b.range, b.unknown_sensor_readings);
  });
  if (describe) {
    for (const auto& f : s.frames_taken_as_base) {
      std::cout << "warning: cloud frame '" << f << "' has no transform in the bag; its points are taken as in the base frame (RosAria's convention)" << std::endl;
    }
    if (s.without_pose) {
      std::cout << "warning: " << s.without_pose << " of " << s.messages << " sonar messages had no pose (first: " << s.first_pose_error
                << ")" << std::endl;
    }
    if (s.unfit_points) std::cout << "warning: " << s.unfit_points << " cloud points lay on no sonar's axis and were skipped" << std::endl;
    if (s.zero_stamps) std::cout << "note: " << s.zero_stamps << " unstamped sonar messages taken at their recording time" << std::endl;
    if (s.transforms_refused) {
      std::cout << "warning: " << s.transforms_refused << " transforms not used (NaN, empty frames, out of order, or stamped"
                << " over a minute after they were recorded)" << std::endl;
    }
  }
  nlohmann::json j;
  j["files"] = in.files;
  j["driver"] = sonarDriverName(c.driver);
  j["range_topics"] = c.range_topics;
  j["cloud_topics"] = c.cloud_topics;
  j["odom_topic"] = c.odom_topic;
  j["odom_frame"] = c.frames.odom_frame;
  j["base_frame"] = c.frames.base_frame;
  j["duration_s"] = c.end_s - c.start_s;
  j["sonar_messages"] = s.messages;
  j["messages_without_pose"] = s.without_pose;
  j["unstamped_messages"] = s.zero_stamps;
  j["transforms_refused"] = s.transforms_refused;
  j["cloud_points_unfit"] = s.unfit_points;
  j["cloud_points_duplicate"] = s.duplicate_points;
  j["cloud_readings_repeated"] = s.repeated_readings;
  return j;
}

void writeSimulatedBag(const std::string& path, const std::string& driver, double cloud_rate_hz, const SimulatedRun& run,
                       const RobotConfig& robot) {
  BagWriteOptions o;
  o.driver = parseSonarDriver(driver, "--driver");
  o.cloud_rate_hz = cloud_rate_hz;
  writeRunBag(path, run, robot, o);
}

#else

nlohmann::json streamBag(const BagInput&, const RobotConfig&, const BagVisit&, bool) { noBagSupport(); }
void writeSimulatedBag(const std::string&, const std::string&, double, const SimulatedRun&, const RobotConfig&) { noBagSupport(); }

#endif

void addConvertCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Convert a ROS bag's sonar and odometry into an observation-only MRPT rawlog (per sonar message: a\n"
      "CObservationOdometry and a CObservationRange, sensor poses from the robot config), for RawLogViewer,\n"
      "rawlog-edit and observations2map.");
  addBagOptions(*cmd, o->bag)->required();
  cmd->add_option("--robot", o->robot, "Robot config (default: the shipped params/b21.yaml; a bare name such as p3dx.yaml: the shipped file)");
  cmd->add_option("--out", o->out, "Rawlog to write (gzip, as MRPT writes them)")->required();
  cmd->callback([&action, o] { action = [o] { runConvert(*o); }; });
}

}  // namespace sonar_nn::cli
