// ROS bags read directly: the same run recorded as a rawlog and as each driver's bag maps alike,
// convert gives MRPT a rawlog of a bag, and a bad bag is refused with a clear error.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud.h>
#include <sensor_msgs/Range.h>
#include <tf2_msgs/TFMessage.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/mapping/mlp_model.h"
#include "sonar_nn_mapping/nn/sensor_net.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

namespace fs = std::filesystem;
const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

struct BagRun {
  std::string dir;
  BagRun() : dir(test::scratchDir("bag")) {
    EXPECT_EQ(cli::run({"plant", "--preset", "plant2", "--out", dir + "/plant"}), 0);
  }
  MapScore score(const std::string& map_dir, const std::string& sim_dir) const {
    const LoadedMap m = loadMapServer(map_dir + "/map.yaml");
    return scoreMap(m.occupancy_probability, loadTruth(dir + "/plant/truth.yaml"), loadTrajectoryPoints(sim_dir + "/truth_path.txt"),
                    ScoreOptions{});
  }
  MapAgreement agreement(const std::string& a, const std::string& b) const {
    return compareMaps(loadMapServer(a + "/map.yaml").occupancy_probability, loadMapServer(b + "/map.yaml").occupancy_probability);
  }
};

// The acceptance bars: mean |dP| below 0.01 over the known cells, balanced accuracy and
// false-free rate within 0.005, wall recall within 0.01. The bag's poses come from TF,
// interpolated between its messages: where a turn starts or stops between two of them (4 of
// plant2's 318 rings) the ring's heading differs by up to 0.9 degrees from the rawlog's exact
// pose, which flips a few wall cells near the threshold; 0.01 of wall recall is 5 of plant2's
// 501 scored wall cells.
void expectSameMap(const BagRun& r, const std::string& sim, const std::string& a, const std::string& b, const std::string& what) {
  const MapAgreement d = r.agreement(a, b);
  const MapScore sa = r.score(a, sim), sb = r.score(b, sim);
  std::printf("[ figures  ] %s: mean |dP| %.4f (max %.3f) over %zu cells; balanced accuracy %.4f vs %.4f, wall recall %.3f vs %.3f\n",
              what.c_str(), d.mean_abs_dp, d.max_abs_dp, d.cells_known, sa.balanced_accuracy, sb.balanced_accuracy, sa.wall_recall,
              sb.wall_recall);
  EXPECT_GT(d.cells_known, 1000u);
  EXPECT_LT(d.mean_abs_dp, 0.01) << what;
  EXPECT_NEAR(sa.balanced_accuracy, sb.balanced_accuracy, 0.005) << what;
  EXPECT_NEAR(sa.wall_recall, sb.wall_recall, 0.01) << what;
  EXPECT_NEAR(sa.false_free_rate, sb.false_free_rate, 0.005) << what;
}

TEST(Bags, EveryDriversBagMapsAsTheRawlogOfTheSameRun) {
  const BagRun r;
  for (const std::string driver : {"range", "rflex", "rosaria"}) {
    const std::string sim = r.dir + "/sim_" + driver, bag = r.dir + "/" + driver + ".bag";
    ASSERT_EQ(cli::run({"simulate", "--plant", r.dir + "/plant/plant.yaml", "--out", sim, "--bag", bag, "--driver", driver}), 0);
    ASSERT_EQ(cli::run({"map", "--rawlog", sim + "/run.rawlog", "--out", sim + "/map_rawlog"}), 0);
    ASSERT_EQ(cli::run({"map", "--bag", bag, "--out", sim + "/map_bag"}), 0);
    expectSameMap(r, sim, sim + "/map_rawlog", sim + "/map_bag", driver + " bag vs rawlog");
    // --poses counts time from the bag's first message as trajectory.txt does: the bag mapped
    // at its own trajectory is the same map, as close as the converted rawlog's below
    // (trajectory.txt's poses are rounded to the micrometre and microradian: on this exact run
    // the maps differ by a few 1e-4 of P on average, on a drifting run they came out identical).
    ASSERT_EQ(cli::run({"map", "--bag", bag, "--poses", sim + "/map_bag/trajectory.txt", "--out", sim + "/map_bag_at_poses"}), 0);
    const MapAgreement at_poses = r.agreement(sim + "/map_bag", sim + "/map_bag_at_poses");
    std::printf("[ figures  ] %s bag at its own trajectory.txt (--poses): mean |dP| %.6f over %zu cells\n", driver.c_str(),
                at_poses.mean_abs_dp, at_poses.cells_known);
    EXPECT_LT(at_poses.mean_abs_dp, 0.002) << driver;
    // convert, then map the rawlog MRPT's tools would read: the bag's map again.
    ASSERT_EQ(cli::run({"convert", "--bag", bag, "--out", sim + "/converted.rawlog"}), 0);
    ASSERT_EQ(cli::run({"map", "--rawlog", sim + "/converted.rawlog", "--out", sim + "/map_converted"}), 0);
    EXPECT_LT(r.agreement(sim + "/map_bag", sim + "/map_converted").mean_abs_dp, 0.002) << driver;
    expectSameMap(r, sim, sim + "/map_rawlog", sim + "/map_converted", driver + " converted vs rawlog");
  }
  // The cloud drivers repeat every sonar's stored reading in each 10 Hz cloud: a bag mapped
  // as if every cloud point were new would count each reading about twice.
  const auto readings = [&](const std::string& d) {
    std::ifstream in(d + "/summary.json");
    return nlohmann::json::parse(in)["readings_used"].get<size_t>();
  };
  EXPECT_NEAR(static_cast<double>(readings(r.dir + "/sim_rosaria/map_bag")), static_cast<double>(readings(r.dir + "/sim_rosaria/map_rawlog")),
              0.02 * readings(r.dir + "/sim_rosaria/map_rawlog"));
}

// Writes a small bag by hand: `sonar` Range messages and, if asked, TF.
void writeBag(const std::string& path, bool with_tf, bool with_sonar) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  for (int k = 0; k < 20; ++k) {
    const ros::Time t(100.0 + 0.1 * k);
    if (with_tf) {
      tf2_msgs::TFMessage tf;
      geometry_msgs::TransformStamped s;
      s.header.stamp = t;
      s.header.frame_id = "odom";
      s.child_frame_id = "base_link";
      s.transform.rotation.w = 1.0;
      tf.transforms.push_back(s);
      bag.write("/tf", t, tf);
    }
    if (with_sonar) {
      sensor_msgs::Range r;
      r.header.stamp = t;
      r.header.frame_id = "sonar_" + std::to_string(k % 24);
      r.range = 1.5f;
      bag.write("/sonar", t, r);
    }
  }
}

int runCapturing(const std::vector<std::string>& args, std::string& err) {
  testing::internal::CaptureStderr();
  const int code = cli::run(args);
  err = testing::internal::GetCapturedStderr();
  return code;
}

// A bag whose TF holds, half way through, a transform stamped at the end of ros::Time, one
// with NaN and one from before TF's cache: every sonar message after them still gets its pose, and the
// three are counted in the summary.
TEST(Bags, CorruptTransformsMidBagDoNotStopTheMapping) {
  const std::string dir = test::scratchDir("bag_corrupt_tf");
  const std::string path = dir + "/corrupt_tf.bag";
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    auto transform = [](const ros::Time& stamp, double x) {
      geometry_msgs::TransformStamped s;
      s.header.stamp = stamp;
      s.header.frame_id = "odom";
      s.child_frame_id = "base_link";
      s.transform.translation.x = x;
      s.transform.rotation.w = 1.0;
      return s;
    };
    for (int k = 0; k < 240; ++k) {
      const ros::Time t(100.0 + 0.05 * k);
      tf2_msgs::TFMessage tf;
      tf.transforms.push_back(transform(t, 0.001 * k));
      if (k == 120) {
        geometry_msgs::TransformStamped end_of_time = transform(t, 0.0);
        end_of_time.header.stamp.sec = 4294967000u;
        tf.transforms.push_back(end_of_time);
        tf.transforms.push_back(transform(t, std::numeric_limits<double>::quiet_NaN()));
        tf.transforms.push_back(transform(ros::Time(t.toSec() - 50.0), 50.0));  // older than TF's cache
      }
      bag.write("/tf", t, tf);
      sensor_msgs::Range r;
      r.header.stamp = t;
      r.header.frame_id = "sonar_" + std::to_string(k % 24);
      r.min_range = 0.15f;
      r.max_range = 6.0f;
      r.range = 1.5f;
      bag.write("/sonar", t, r);
    }
  }
  testing::internal::CaptureStdout();
  ASSERT_EQ(cli::run({"map", "--bag", path, "--out", dir + "/map"}), 0);
  const std::string out = testing::internal::GetCapturedStdout();
  std::ifstream in(dir + "/map/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::printf("[ figures  ] bag with corrupt TF half way: %zu readings used, %zu sonar messages without a pose, %zu transforms refused\n",
              j["readings_used"].get<size_t>(), j["bag"]["messages_without_pose"].get<size_t>(),
              j["bag"]["transforms_refused"].get<size_t>());
  EXPECT_EQ(j["readings_used"].get<size_t>(), 240u);
  EXPECT_EQ(j["bag"]["messages_without_pose"].get<size_t>(), 0u);
  EXPECT_GE(j["bag"]["transforms_refused"].get<size_t>(), 2u);  // the end of time and NaN at least
  EXPECT_NE(out.find("transforms not used"), std::string::npos) << out;
}

TEST(Bags, BadBagsAreRefusedWithAClearErrorAndNothingWritten) {
  const std::string dir = test::scratchDir("badbag");
  std::string err;
  // No sonar topic.
  writeBag(dir + "/no_sonar.bag", true, false);
  EXPECT_EQ(runCapturing({"map", "--bag", dir + "/no_sonar.bag", "--out", dir + "/m1"}, err), 2);
  EXPECT_NE(err.find("no sonar topic"), std::string::npos) << err;
  EXPECT_NE(err.find("/tf"), std::string::npos) << err;  // says what the bag does hold
  EXPECT_FALSE(fs::exists(dir + "/m1"));
  // Sonar, but neither TF nor odometry.
  writeBag(dir + "/no_tf.bag", false, true);
  EXPECT_EQ(runCapturing({"map", "--bag", dir + "/no_tf.bag", "--out", dir + "/m2"}, err), 2);
  EXPECT_NE(err.find("no robot poses"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir + "/m2"));
  // TF, but for other frames than the robot's.
  EXPECT_EQ(runCapturing({"map", "--bag", dir + "/no_sonar.bag", "--sonar-topic", "/tf", "--out", dir + "/m3"}, err), 2);
  writeBag(dir + "/ok.bag", true, true);
  EXPECT_EQ(runCapturing({"map", "--bag", dir + "/ok.bag", "--base-frame", "base_footprint", "--out", dir + "/m3"}, err), 2);
  EXPECT_NE(err.find("base_footprint"), std::string::npos) << err;
  EXPECT_NE(err.find("base_link"), std::string::npos) << err;  // the frames the bag has
  EXPECT_FALSE(fs::exists(dir + "/m3"));
  // The good one maps.
  EXPECT_EQ(cli::run({"map", "--bag", dir + "/ok.bag", "--out", dir + "/m4"}), 0);
  EXPECT_TRUE(fs::exists(dir + "/m4/map.yaml"));
  // Truncated (a recording cut short): rosbag cannot index it.
  {
    std::ifstream in(dir + "/ok.bag", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir + "/cut.bag", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_EQ(runCapturing({"map", "--bag", dir + "/cut.bag", "--out", dir + "/m5"}, err), 2);
  EXPECT_NE(err.find("cut.bag"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir + "/m5"));
  EXPECT_EQ(runCapturing({"convert", "--bag", dir + "/cut.bag", "--out", dir + "/c.rawlog"}, err), 2);
  EXPECT_FALSE(fs::exists(dir + "/c.rawlog"));
  // Not a bag at all.
  std::ofstream(dir + "/text.bag") << "hello\n";
  EXPECT_EQ(runCapturing({"map", "--bag", dir + "/text.bag", "--out", dir + "/m6"}, err), 2);
  EXPECT_NE(err.find("text.bag"), std::string::npos) << err;
}

// A cloud with a NaN point, or with more points than the robot has sonars, names the topic
// and the message; --keep-partial maps what came before.
TEST(Bags, MalformedCloudsNameTheTopicAndMessage) {
  const std::string dir = test::scratchDir("badcloud");
  const RobotConfig p3dx = loadRobotConfig(kParams + "p3dx.yaml");
  for (const std::string kind : {"nan", "many"}) {
    const std::string path = dir + "/" + kind + ".bag";
    {
      rosbag::Bag bag(path, rosbag::bagmode::Write);
      for (int k = 0; k < 30; ++k) {
        const ros::Time t(100.0 + 0.1 * k);
        tf2_msgs::TFMessage tf;
        geometry_msgs::TransformStamped s;
        s.header.stamp = t;
        s.header.frame_id = "odom";
        s.child_frame_id = "base_link";
        s.transform.translation.x = 0.01 * k;
        s.transform.rotation.w = 1.0;
        tf.transforms.push_back(s);
        bag.write("/tf", t, tf);
        sensor_msgs::PointCloud c;
        c.header.stamp = t;
        c.header.frame_id = "sonar";
        for (const auto& m : p3dx.sonars) {
          geometry_msgs::Point32 p;
          p.x = static_cast<float>(m.x_m + (1.0 + 0.01 * k) * std::cos(m.yaw_rad));
          p.y = static_cast<float>(m.y_m + (1.0 + 0.01 * k) * std::sin(m.yaw_rad));
          c.points.push_back(p);
        }
        if (k == 17 && kind == "nan") c.points[4].x = std::numeric_limits<float>::quiet_NaN();
        if (k == 17 && kind == "many") c.points.push_back(c.points[0]);
        bag.write("/RosAria/sonar", t, c);
      }
    }
    std::string err;
    EXPECT_EQ(runCapturing({"map", "--bag", path, "--robot", kParams + "p3dx.yaml", "--out", dir + "/m_" + kind}, err), 2);
    EXPECT_NE(err.find("/RosAria/sonar, message 17"), std::string::npos) << err;
    EXPECT_NE(err.find(kind == "nan" ? "not finite" : "17 points"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir + "/m_" + kind));
    EXPECT_EQ(cli::run({"map", "--bag", path, "--robot", kParams + "p3dx.yaml", "--keep-partial", "--out", dir + "/p_" + kind}), 0);
    std::ifstream in(dir + "/p_" + kind + "/summary.json");
    const auto summary = nlohmann::json::parse(in);
    EXPECT_TRUE(summary["partial"].get<bool>());
    EXPECT_GT(summary["rings"].get<size_t>(), 0u);
  }
}

// Behind a front-only array no sonar looks: the network is taught "unknown" there, and the
// local map leaves those cells at 0.5, so hundreds of rings cannot turn them into free space.
TEST(FrontArray, TheLocalMapBehindTheRobotStaysUnknown) {
  const RobotConfig front = loadRobotConfig(kParams + "p3dx_front.yaml");
  const std::string net_file = shippedNetworkFor(front.name);
  ASSERT_NE(net_file.find("p3dx_front_mlp.yaml"), std::string::npos);
  const MlpInverseModel model(loadSensorNet(net_file), front, LocalMapGeometry{}, net_file);
  SonarRing ring;
  // A rough wall 1.2 m ahead (x = 1.2 + mount x), seen by every sonar that faces it.
  ring.range_m.assign(front.sonars.size(), front.range.max_m);
  for (size_t i = 0; i < front.sonars.size(); ++i) {
    const double c = std::cos(front.sonars[i].yaw_rad);
    if (c > 0.3) ring.range_m[i] = (1.2 + 0.17 - front.sonars[i].x_m) / c;
  }
  LocalMap out;
  model.fillLocalMap(ring, out);
  const LocalMapGeometry& g = out.geometry;
  int behind = 0, ahead_free = 0, ahead = 0;
  double ahead_sum = 0.0;
  for (int j = 0; j < g.cells; ++j) {
    for (int i = 0; i < g.cells; ++i) {
      if (g.isFootprint(i, j)) continue;
      const Vec2 c = g.cellCentre(i, j);
      const double bearing = std::abs(std::atan2(c.y(), c.x()));
      if (bearing > 110.0 * M_PI / 180) {
        EXPECT_DOUBLE_EQ(out.p_occ[g.index(i, j)], 0.5);
        ++behind;
      } else if (bearing < 5.0 * M_PI / 180 && c.norm() > 0.5 && c.norm() < 1.0) {
        ++ahead;
        ahead_sum += out.p_occ[g.index(i, j)];
        ahead_free += out.p_occ[g.index(i, j)] < 0.5;
      }
    }
  }
  std::printf("[ figures  ] front array: %d cells behind the robot left at 0.5; straight ahead %d of %d cells below 0.5, mean P %.3f\n",
              behind, ahead_free, ahead, ahead_sum / ahead);
  EXPECT_GT(behind, 50);
  // Ahead, short of the echo, the map says free.
  EXPECT_EQ(ahead_free, ahead);
  EXPECT_LT(ahead_sum / ahead, 0.35);
}

}  // namespace
}  // namespace sonar_nn
