// The fuzz harnesses of what reaches the package from ROS (test/fuzz/harnesses.h has the
// file parsers'): sonar messages as the node and the bag reader convert them, and ROS bags.
// Shared by the libFuzzer executables (scripts/fuzz.sh) and fuzz_regression_test.
#pragma once

#include <sensor_msgs/PointCloud.h>
#include <sensor_msgs/Range.h>
#include <tf2/buffer_core.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include "harnesses.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"
#include "sonar_nn_mapping/ros/bag_reader.h"
#include "sonar_nn_mapping/ros/sonar_messages.h"

namespace sonar_nn::fuzz {

/// The input read as the fields of messages: every value takes its bytes as they come
/// (any float bit pattern: NaN, infinities, denormals), and a field past the end reads 0.
class FieldReader {
 public:
  explicit FieldReader(const std::string& bytes) : s_(bytes) {}
  bool done() const { return at_ >= s_.size(); }
  uint8_t u8() { return done() ? 0 : static_cast<uint8_t>(s_[at_++]); }
  uint32_t u32() {
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<uint32_t>(u8()) << (8 * k);
    return v;
  }
  float f32() {
    const uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  /// A frame id: one of the names real robots use (so that transforms and messages meet),
  /// or bytes of the input, up to 255 of them.
  std::string frame() {
    static const char* const kNames[] = {"odom", "base_link", "body", "sonar", "sonar_0", "sonar_5", "sonar_23",
                                         "/base_link", "map", "", "sonar_ring"};
    const uint8_t pick = u8();
    constexpr uint8_t kCount = sizeof kNames / sizeof kNames[0];
    if (pick < 200) return kNames[pick % kCount];
    std::string out;
    const uint8_t n = u8();
    for (uint8_t k = 0; k < n && !done(); ++k) out.push_back(static_cast<char>(u8()));
    return out;
  }
  /// A stamp as the wire carries it: seconds and nanoseconds as given (nanoseconds may exceed
  /// a second), mostly near the last stamp so that transforms and messages meet in time.
  ros::Time stamp(ros::Time& last) {
    const uint8_t how = u8();
    ros::Time t;
    if (how < 128) {  // a little after the last (time runs on)
      const uint32_t step = 1000000u * (how % 64);
      t.sec = last.sec + (last.nsec + step) / 1000000000u;
      t.nsec = (last.nsec + step) % 1000000000u;
    } else if (how < 160) {  // backwards, as when a bag loops
      t.sec = last.sec > (how - 127u) ? last.sec - (how - 127u) : 0;
      t.nsec = last.nsec;
    } else {  // anything
      t.sec = u32();
      t.nsec = u32();
    }
    last = t;
    return t;
  }

 private:
  const std::string& s_;
  size_t at_ = 0;
};

/// Sonar messages: the input is a run of transforms, Range messages and PointCloud messages
/// with arbitrary frame ids, stamps and values, converted as the live node converts them
/// (SonarMessageConverter, then SonarGridMap::offerReading into a map with pose correction).
/// The first byte picks the robot and driver convention (B21 rflex clouds, P3-DX RosAria
/// clouds, per-sonar Range). A message refused as malformed is a correct answer; so is a
/// transform TF refuses. `stats`, when given, receives the map's counters.
inline bool sonarMessages(const std::string& input, InsertionStats* stats = nullptr) {
  // The node's defaults: the shipped network maps and corrects the poses. Built once; each
  // input gets fresh copies (no state carries over from one input to the next).
  struct Setup {
    RobotConfig robot;
    SonarFrames frames;
    std::shared_ptr<RingInserter> inserter;
    std::shared_ptr<const InverseSensorModel> learned;
    Setup(const std::string& robot_file, SonarDriver driver) : robot(loadRobotConfig(robot_file)) {
      frames.driver = driver;
      inserter = makeInserter("mlp", robot, "", LocalMapGeometry{});
      learned = makeLearnedModel(robot, "");
    }
  };
  static const Setup kSetups[3] = {
      {SONAR_NN_SOURCE_DIR "/params/b21.yaml", SonarDriver::kRflex},
      {SONAR_NN_SOURCE_DIR "/params/p3dx.yaml", SonarDriver::kRosAria},
      {SONAR_NN_SOURCE_DIR "/params/b21.yaml", SonarDriver::kRange},
  };
  FieldReader in(input);
  const Setup& setup = kSetups[in.u8() % 3];
  SonarMessageConverter converter(setup.robot, setup.frames);
  tf2::BufferCore tf(ros::Duration(10.0));
  SonarGridMap map(-5.0f, 5.0f, -5.0f, 5.0f, 0.1f);
  map.configure(setup.robot, setup.inserter->clone());
  map.setPoseCorrector(std::make_unique<PoseCorrector>(setup.learned));
  ros::Time last(100, 0);
  auto offer = [&](const ConvertedSonar& c) {
    for (const MessageReading& r : c.readings) map.offerReading(r.index, r.range_m, c.pose, c.stamp.toSec());
  };
  for (int op = 0; op < 1024 && !in.done(); ++op) {
    try {
      switch (in.u8() % 3) {
        case 0: {
          geometry_msgs::TransformStamped t;
          t.header.frame_id = in.frame();
          t.child_frame_id = in.frame();
          t.header.stamp = in.stamp(last);
          t.transform.translation.x = in.f32();
          t.transform.translation.y = in.f32();
          t.transform.translation.z = in.f32();
          const float yaw = in.f32();
          t.transform.rotation.z = std::sin(yaw / 2.0);
          t.transform.rotation.w = std::cos(yaw / 2.0);
          const bool is_static = in.u8() & 1;
          // As the node's TF intake and the bag reader take them (no arrival time here, so no
          // lead check: far-future stamps reach tf2).
          storeTransform(tf, t, "fuzz", is_static, ros::Time());
          break;
        }
        case 1: {
          sensor_msgs::Range m;
          m.header.frame_id = in.frame();
          m.header.stamp = in.stamp(last);
          m.radiation_type = in.u8();
          m.field_of_view = in.f32();
          m.min_range = in.f32();
          m.max_range = in.f32();
          m.range = in.f32();
          offer(converter.range(m, tf));
          break;
        }
        default: {
          sensor_msgs::PointCloud m;
          m.header.frame_id = in.frame();
          m.header.stamp = in.stamp(last);
          const uint8_t n = in.u8() % 40;
          for (uint8_t k = 0; k < n && !in.done(); ++k) {
            geometry_msgs::Point32 p;
            p.x = in.f32();
            p.y = in.f32();
            p.z = in.f32();
            m.points.push_back(p);
          }
          for (const ConvertedSonar& c : converter.cloud(in.u8() & 1 ? "/sonar" : "/sonar_cloud_body", m, tf)) offer(c);
          break;
        }
      }
    } catch (const MalformedMessageError&) {
    } catch (const std::exception& e) {
      std::fprintf(stderr, "unclear error (not a MalformedMessageError): %s\n", e.what());
      return false;
    }
  }
  if (stats) *stats = map.stats();
  return true;
}

/// ROS bags, read with the robot config their driver needs: the first byte picks the B21 or
/// the P3-DX, the rest is the bag file. A damaged bag is a clear error (InputError naming the
/// file, or DamagedInputError naming the record).
inline bool rosBag(const std::string& input) {
  static const RobotConfig kRobots[2] = {loadRobotConfig(SONAR_NN_SOURCE_DIR "/params/b21.yaml"),
                                         loadRobotConfig(SONAR_NN_SOURCE_DIR "/params/p3dx.yaml")};
  const RobotConfig& robot = kRobots[input.empty() ? 0 : static_cast<uint8_t>(input[0]) % 2];
  const std::string path = scratchPath(".bag");
  writeBytes(path, input.empty() ? input : input.substr(1));
  return clearErrorOnly([&] {
    BagReadOptions options;
    options.files = {path};
    BagReader reader(options, robot);
    size_t n = 0;
    reader.forEachObservation([&](const BagObservation&) { ++n; });
  });
}

/// Any harness by name: the ROS ones (sonar_messages, ros_bag), else runHarness's.
inline bool runHarnessWithRos(const std::string& name, const std::string& input) {
  if (name == "sonar_messages") return sonarMessages(input);
  if (name == "ros_bag") return rosBag(input);
  return runHarness(name, input);
}

}  // namespace sonar_nn::fuzz
