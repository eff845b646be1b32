#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "msg_conversion.h"
#include "sonar_nn_mapping/ros/sonar_messages.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"
#include "sonar_nn_mapping/sensor/reading.h"

namespace sonar_nn::ros_bridge {
namespace {

const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

TEST(RangeConversion, FollowsRep117) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(interpretReading(kInf, 0.15, 6.0).kind, ReadingKind::kNoEcho);
  EXPECT_DOUBLE_EQ(interpretReading(kInf, 0.15, 6.0).range_m, 6.0);
  EXPECT_EQ(interpretReading(-kInf, 0.15, 6.0).kind, ReadingKind::kTooClose);
  EXPECT_DOUBLE_EQ(interpretReading(-kInf, 0.15, 6.0).range_m, 0.15);
  EXPECT_EQ(interpretReading(std::nan(""), 0.15, 6.0).kind, ReadingKind::kInvalid);
  EXPECT_EQ(interpretReading(-0.5, 0.15, 6.0).kind, ReadingKind::kInvalid);
  EXPECT_EQ(interpretReading(2.5, 0.15, 6.0).kind, ReadingKind::kEcho);
  EXPECT_DOUBLE_EQ(interpretReading(2.5, 0.15, 6.0).range_m, 2.5);
  EXPECT_EQ(interpretReading(7.0, 0.15, 6.0).kind, ReadingKind::kNoEcho);
  EXPECT_EQ(interpretReading(0.1, 0.15, 6.0).kind, ReadingKind::kTooClose);
  EXPECT_DOUBLE_EQ(interpretReading(0.1, 0.15, 6.0).range_m, 0.15);
}

// The same readings through a rawlog observation (the plugin, `sonar_nn map`) and through
// Range messages (mapper_node) give the same counts and the same map.
TEST(RangeConversion, RawlogAndRangeMessagesAreCountedAlike) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  const float kInf = std::numeric_limits<float>::infinity();
  const std::vector<float> specials{std::nanf(""), kInf, -kInf, -1.0f, 0.05f, 7.5f, 1.2f};
  auto makeMap = [&] {
    auto m = std::make_unique<SonarGridMap>(-4, 4, -4, 4, 0.05f);
    m->configure(b21, makeInserter("cone", b21, "", LocalMapGeometry{}));
    return m;
  };
  auto via_rawlog = makeMap();
  auto via_messages = makeMap();
  tf2::BufferCore tf(ros::Duration(100.0));
  SonarMessageConverter converter(b21, SonarFrames{});
  for (int round = 0; round < 6; ++round) {
    const bool has_pose = round > 0;  // the first round comes before any odometry
    const Pose2 pose{0.1 * round, 0.0, 0.0};
    const double t = 100.0 + round;
    mrpt::obs::CObservationRange obs;
    obs.timestamp = mrpt::Clock::fromDouble(t);
    std::vector<sensor_msgs::Range> msgs;
    for (int k = 0; k < 26; ++k) {  // 24 sonars and two ids no sonar has
      const float range = specials[(k + round) % specials.size()];
      mrpt::obs::CObservationRange::TMeasurement m;
      m.sensorID = static_cast<uint16_t>(k < 24 ? k : 90 + k);
      m.sensedDistance = range;
      obs.sensedData.push_back(m);
      sensor_msgs::Range r;
      r.header.stamp = ros::Time(t);
      r.header.frame_id = "sonar_" + std::to_string(m.sensorID);
      r.range = range;
      msgs.push_back(r);
    }
    if (has_pose) {
      via_rawlog->insertObservation(obs, mrpt::poses::CPose3D(pose.x, pose.y, 0, pose.phi, 0, 0));
      tf.setTransform(odomTransform(mrpt::poses::CPose2D(pose.x, pose.y, pose.phi), ros::Time(t), "odom", "base_link"), "test");
    } else {
      via_rawlog->insertObservation(obs, std::nullopt);
    }
    for (const auto& r : msgs) {
      const ConvertedSonar c = converter.range(r, tf);
      for (const auto& reading : c.readings) via_messages->offerReading(reading.index, reading.range_m, c.pose, t);
    }
  }
  const InsertionStats& a = via_rawlog->stats();
  const InsertionStats& b = via_messages->stats();
  std::printf("[ figures  ] rawlog:   %s\n[ figures  ] messages: %s\n", describeStats(a).c_str(), describeStats(b).c_str());
  EXPECT_EQ(describeStats(a), describeStats(b));
  EXPECT_GT(a.skipped[SkipReason::kUnknownSensor], 0u);
  EXPECT_GT(a.skipped[SkipReason::kNaNRange], 0u);
  EXPECT_GT(a.skipped[SkipReason::kNegativeRange], 0u);
  EXPECT_GT(a.skipped[SkipReason::kNoPose], 0u);
  EXPECT_GT(a.no_echo, 0u);
  EXPECT_GT(a.too_close, 0u);
  EXPECT_GT(a.rings, 0u);
  EXPECT_TRUE(via_rawlog->getRawMap() == via_messages->getRawMap());
}

TEST(MessageBuilders, RangeAndOdometryTransformFollowRep117AndRep105) {
  mrpt::obs::CObservationRange obs;
  obs.minSensorDistance = 0.15f;
  obs.maxSensorDistance = 6.0f;
  obs.sensorConeApperture = 0.44f;
  mrpt::obs::CObservationRange::TMeasurement m;
  m.sensorID = 7;
  m.sensedDistance = 2.5f;
  const ros::Time stamp(1234.5);
  sensor_msgs::Range r = rangeMessage(obs, m, stamp);
  EXPECT_EQ(r.header.frame_id, "sonar_7");
  EXPECT_EQ(r.header.stamp, stamp);
  EXPECT_EQ(r.radiation_type, sensor_msgs::Range::ULTRASOUND);
  EXPECT_FLOAT_EQ(r.range, 2.5f);
  EXPECT_FLOAT_EQ(r.field_of_view, 0.44f);
  EXPECT_FLOAT_EQ(r.min_range, 0.15f);
  EXPECT_FLOAT_EQ(r.max_range, 6.0f);
  m.sensedDistance = 6.0f;  // no echo within range: +Inf under REP 117
  r = rangeMessage(obs, m, stamp);
  EXPECT_TRUE(std::isinf(r.range) && r.range > 0);
  const auto t = odomTransform(mrpt::poses::CPose2D(1.0, -2.0, M_PI / 2), stamp, "odom", "base_link");
  EXPECT_EQ(t.header.frame_id, "odom");
  EXPECT_EQ(t.child_frame_id, "base_link");
  EXPECT_DOUBLE_EQ(t.transform.translation.x, 1.0);
  EXPECT_DOUBLE_EQ(t.transform.translation.y, -2.0);
  EXPECT_NEAR(t.transform.rotation.z, std::sin(M_PI / 4), 1e-12);
  EXPECT_NEAR(t.transform.rotation.w, std::cos(M_PI / 4), 1e-12);
  EXPECT_DOUBLE_EQ(t.transform.rotation.x, 0.0);
}

TEST(FrameIds, NameOrMountPoseIdentifiesTheSonar) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  EXPECT_EQ(sonarIndexFromFrameId("sonar_7", b21), 7);
  EXPECT_EQ(sonarIndexFromFrameId("base_sonar23", b21), 23);
  EXPECT_EQ(sonarIndexFromFrameId("sonar_24", b21), -1);
  EXPECT_EQ(sonarIndexFromFrameId("laser", b21), -1);
  // A number far too long for int (std::stoi would throw inside a ROS callback).
  EXPECT_EQ(sonarIndexFromFrameId("sonar_123456789012345678901234567890", b21), -1);
  EXPECT_EQ(sonarIndexFromFrameId("sonar_0000000000000000000000000007", b21), -1);
  EXPECT_EQ(sonarIndexFromFrameId(std::string(100000, '9'), b21), -1);
  const double a = 5 * 15.0 * M_PI / 180;
  EXPECT_EQ(sonarIndexFromMountPose(0.26 * std::cos(a), 0.26 * std::sin(a), a, b21), 5);
  EXPECT_EQ(sonarIndexFromMountPose(0.0, 0.0, 0.0, b21), -1);
}

geometry_msgs::Point32 pointOnAxis(const SonarMount& m, double range) {
  geometry_msgs::Point32 p;
  p.x = static_cast<float>(m.x_m + range * std::cos(m.yaw_rad));
  p.y = static_cast<float>(m.y_m + range * std::sin(m.yaw_rad));
  return p;
}

TEST(SonarCloud, PointsGoToTheSonarWhoseAxisTheyLieOnAndMissingSonarsAreNoEcho) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  std::vector<Vec2> points;
  auto add = [&](int index, double range) {
    const auto p = pointOnAxis(b21.sonars[index], range);
    points.emplace_back(p.x, p.y);
  };
  add(0, 1.0);
  add(5, 0.4);
  add(23, 1.9);
  add(12, 0.75);
  points.emplace_back(std::cos(0.12), std::sin(0.12));  // 7 degrees off sonar 0's bearing
  const CloudAssignment a = assignCloudPoints(points, b21);
  ASSERT_EQ(a.readings.size(), 24u);
  EXPECT_EQ(a.unfit, 1u);
  EXPECT_NEAR(a.readings[0].range_m, 1.0, 1e-5);
  EXPECT_NEAR(a.readings[5].range_m, 0.4, 1e-5);
  EXPECT_NEAR(a.readings[12].range_m, 0.75, 1e-5);
  EXPECT_NEAR(a.readings[23].range_m, 1.9, 1e-5);
  int echoes = 0;
  for (const auto& r : a.readings) {
    echoes += r.echo;
    if (!r.echo) {
      EXPECT_DOUBLE_EQ(r.range_m, b21.range.max_m);
    }
  }
  EXPECT_EQ(echoes, 4);
}

// The Pioneer's sonars are not on a ring around the centre: a point's bearing must be seen
// from the mount. Sonar 3 (x 0.166, y 0.027, 10 degrees) reading 0.5 m: from the robot centre
// the point lies at 9.6 degrees, nearer no other axis, and its range is 0.5, not |p| = 0.67.
TEST(SonarCloud, PioneerRangesAreFromTheMountAndNoEchoFiveMetresOut) {
  const RobotConfig p3dx = loadRobotConfig(kParams + "p3dx.yaml");
  std::vector<Vec2> points;
  for (int i : {3, 8, 12}) {
    const auto p = pointOnAxis(p3dx.sonars[i], i == 12 ? p3dx.range.max_m : 0.5);
    points.emplace_back(p.x, p.y);
  }
  const CloudAssignment a = assignCloudPoints(points, p3dx);
  EXPECT_EQ(a.unfit, 0u);
  EXPECT_NEAR(a.readings[3].range_m, 0.5, 1e-6);
  EXPECT_TRUE(a.readings[3].echo);
  EXPECT_NEAR(a.readings[8].range_m, 0.5, 1e-6);
  EXPECT_FALSE(a.readings[12].echo);  // RosAria's no echo: a point 5 m out
  EXPECT_GT(points[0].norm(), 0.6);
}

// A driver re-publishes every sonar's stored reading each cycle: only the banks that fired
// since the last cloud give new readings, each at the instant of its bank.
TEST(SonarCloud, FiringTrackerTellsNewReadingsFromRepeats) {
  const RobotConfig p3dx = loadRobotConfig(kParams + "p3dx_front.yaml");  // 8 banks of one, 40 ms apart
  CloudFiringTracker tracker(p3dx);
  std::vector<CloudReading> r(8);
  for (int i = 0; i < 8; ++i) r[i] = CloudReading{i, p3dx.range.max_m, false};
  // t = 0: sonars 0 and 1 have echoes, the rest have not fired yet.
  r[0] = CloudReading{0, 1.0, true};
  r[1] = CloudReading{1, 1.5, true};
  auto ages = tracker.newReadings(r, 0.0);
  EXPECT_TRUE(ages[0] && ages[1]);
  EXPECT_FALSE(ages[4]);
  // t = 0.1: sonar 2 changed and sonars 3, 4 fired without an echo; 0 and 1 are repeats.
  r[2] = CloudReading{2, 2.0, true};
  ages = tracker.newReadings(r, 0.1);
  EXPECT_FALSE(ages[0]);
  EXPECT_FALSE(ages[1]);
  ASSERT_TRUE(ages[2]);
  EXPECT_NEAR(*ages[2], 0.0, 1e-9);  // the latest bank that changed fired at the cloud's time
  EXPECT_FALSE(ages[3]);             // not known to have fired yet (nothing after bank 2 changed)
  // t = 0.22: nothing changed; three banks (3, 4, 5) fired in 120 ms, seeing nothing.
  ages = tracker.newReadings(r, 0.22);
  ASSERT_TRUE(ages[3] && ages[4] && ages[5]);
  EXPECT_FALSE(ages[6]);
  EXPECT_FALSE(ages[2]);
  EXPECT_NEAR(*ages[3], *ages[5] + 0.08, 1e-9);
  // Sonar 0 fires again and sees the same: at t = 0.34 banks 6, 7 and 0 have fired.
  ages = tracker.newReadings(r, 0.34);
  EXPECT_TRUE(ages[0] && ages[6] && ages[7]);
  EXPECT_FALSE(ages[1]);
  EXPECT_GT(tracker.repeats(), 0u);
}

// A robot standing silent for minutes, then a bag looping back in time: the banks counted by
// time fired within the last ring before the cloud, and time running back fires none.
TEST(SonarCloud, FiringTrackerAfterALongSilenceAndWhenTimeRunsBack) {
  const RobotConfig p3dx = loadRobotConfig(kParams + "p3dx_front.yaml");  // 8 banks of one, 40 ms apart
  CloudFiringTracker tracker(p3dx);
  std::vector<CloudReading> r(8);
  for (int i = 0; i < 8; ++i) r[i] = CloudReading{i, 1.0 + 0.1 * i, true};
  tracker.newReadings(r, 100.0);
  auto ages = tracker.newReadings(r, 400.0);  // five minutes on, nothing changed
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(ages[i]) << i;
    EXPECT_LE(*ages[i], 8 * 0.04 + 1e-9) << i;  // not five minutes old
  }
  ages = tracker.newReadings(r, 50.0);  // time ran back: nothing changed, nothing fired
  for (int i = 0; i < 8; ++i) EXPECT_FALSE(ages[i]) << i;
  r[2].range_m = 2.5;  // a new reading after the jump is new, at the cloud's time
  ages = tracker.newReadings(r, 50.1);
  ASSERT_TRUE(ages[2]);
  EXPECT_NEAR(*ages[2], 0.0, 1e-9);
}

// Stamps at the ends of ros::Time: a nanosecond field of a second or more is refused as
// malformed; a cloud stamped just after time zero gets no reading from before it; a
// transform TF cannot store or interpolate gives no pose, with the reason.
TEST(SonarCloud, ConverterRefusesBadStampsAndSurvivesTransformsAtTheEndOfTime) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  SonarFrames frames;
  frames.driver = SonarDriver::kRange;
  SonarMessageConverter converter(b21, frames);
  tf2::BufferCore tf(ros::Duration(10.0));
  sensor_msgs::Range range;
  range.header.frame_id = "sonar_3";
  range.range = 1.0f;
  range.header.stamp.sec = 5;
  range.header.stamp.nsec = 1500000000u;
  EXPECT_THROW(converter.range(range, tf), MalformedMessageError);

  // A transform stamped near the end of ros::Time beside one at 5 s: tf2 throws
  // std::runtime_error (not a TransformException) when asked between them.
  tf.setTransform(odomTransform(mrpt::poses::CPose2D(1.0, 1.0, 0.0), ros::Time(5.0), "odom", "base_link"), "test");
  geometry_msgs::TransformStamped late = odomTransform(mrpt::poses::CPose2D(1.0, 1.0, 0.0), ros::Time(5.0), "odom", "base_link");
  late.header.stamp.sec = 4294967000u;
  try {
    tf.setTransform(late, "test");
  } catch (const std::exception&) {  // tf2 may refuse to store it at all
  }
  range.header.stamp = ros::Time(2000000000.0);
  ConvertedSonar c;
  ASSERT_NO_THROW(c = converter.range(range, tf));
  EXPECT_FALSE(c.pose);
  EXPECT_FALSE(c.pose_error.empty());

  frames.driver = SonarDriver::kRflex;
  SonarMessageConverter rflex(b21, frames);
  sensor_msgs::PointCloud cloud;
  cloud.header.frame_id = "body";
  cloud.header.stamp = ros::Time(0, 1000);  // a microsecond after time zero
  for (const auto& m : b21.sonars) cloud.points.push_back(pointOnAxis(m, 1.25));
  std::vector<ConvertedSonar> out;
  ASSERT_NO_THROW(out = rflex.cloud("/sonar_cloud_body", cloud, tf));
  for (auto& m : cloud.points) m.x *= 1.1f;  // every bank changed: several firing instants
  cloud.header.stamp = ros::Time(0, 2000);
  ASSERT_NO_THROW(out = rflex.cloud("/sonar_cloud_body", cloud, tf));
  for (const auto& o : out) EXPECT_GE(o.stamp.toSec(), 0.0);
}

TEST(SonarCloud, ConverterTakesRosAriasUntransformedFrameAsTheBaseAndRefusesBadClouds) {
  const RobotConfig p3dx = loadRobotConfig(kParams + "p3dx.yaml");
  SonarFrames frames;
  frames.driver = SonarDriver::kRosAria;
  SonarMessageConverter converter(p3dx, frames);
  tf2::BufferCore tf(ros::Duration(100.0));
  tf.setTransform(odomTransform(mrpt::poses::CPose2D(2.0, 1.0, 0.5), ros::Time(10.0), "odom", "base_link"), "test");
  sensor_msgs::PointCloud cloud;
  cloud.header.stamp = ros::Time(10.0);
  cloud.header.frame_id = "sonar";
  for (const auto& m : p3dx.sonars) cloud.points.push_back(pointOnAxis(m, 1.25));
  const auto out = converter.cloud("/RosAria/sonar", cloud, tf);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(out[0].pose);
  EXPECT_NEAR(out[0].pose->x, 2.0, 1e-9);
  EXPECT_NEAR(out[0].pose->phi, 0.5, 1e-9);
  ASSERT_EQ(out[0].readings.size(), 16u);
  for (const auto& r : out[0].readings) EXPECT_NEAR(r.range_m, 1.25, 1e-5);
  EXPECT_EQ(converter.framesTakenAsBase(), std::vector<std::string>{"sonar"});

  cloud.points[3].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(converter.cloud("/RosAria/sonar", cloud, tf), MalformedMessageError);
  cloud.points[3].y = 0.0f;
  cloud.points.push_back(cloud.points[0]);  // 17 points for 16 sonars
  EXPECT_THROW(converter.cloud("/RosAria/sonar", cloud, tf), MalformedMessageError);

  // Another driver's cloud in a frame TF does not know has no pose, and says why.
  frames.driver = SonarDriver::kRflex;
  frames.base_frame = "base_link";
  SonarMessageConverter rflex(p3dx, frames);
  cloud.points.pop_back();
  const auto none = rflex.cloud("/sonar_cloud", cloud, tf);
  ASSERT_FALSE(none.empty());
  EXPECT_FALSE(none[0].pose);
  EXPECT_NE(none[0].pose_error.find("sonar"), std::string::npos);
}

TEST(GridConversion, ProbabilitiesAndUnknown) {
  SonarGridMap grid(-1, 1, -2, 2, 0.1f);
  grid.fuseOccupancy(3, 4, 0.95);
  grid.fuseOccupancy(6, 7, 0.05);
  grid.flushToCells();
  nav_msgs::OccupancyGrid g;
  toOccupancyGrid(grid, "odom", g);
  EXPECT_EQ(g.header.frame_id, "odom");
  EXPECT_EQ(g.info.width, 20u);
  EXPECT_EQ(g.info.height, 40u);
  EXPECT_FLOAT_EQ(g.info.origin.position.y, -2.0f);
  EXPECT_GE(g.data[4 * 20 + 3], 90);
  EXPECT_LE(g.data[7 * 20 + 6], 10);
  EXPECT_EQ(g.data[0], -1);
  LocalMap local;
  local.p_occ[local.geometry.index(20, 12)] = 0.9;
  localMapToOccupancyGrid(local, "base_link", g);
  EXPECT_EQ(g.info.width, 24u);
  EXPECT_FLOAT_EQ(g.info.origin.position.x, -1.44f);
  EXPECT_EQ(g.data[12 * 24 + 20], 90);
}

}  // namespace
}  // namespace sonar_nn::ros_bridge
