#include "sonar_nn_mapping/ros/bag_reader.h"

#include <mrpt/system/datetime.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <map>
#include <set>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn {
namespace {

constexpr const char* kRangeType = "sensor_msgs/Range";
constexpr const char* kCloudType = "sensor_msgs/PointCloud";
constexpr const char* kOdometryType = "nav_msgs/Odometry";

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "(none)" : s;
}

bool isTfTopic(const std::string& topic) { return topic == "/tf" || topic == "tf"; }
bool isTfStaticTopic(const std::string& topic) { return topic == "/tf_static" || topic == "tf_static"; }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

}  // namespace

struct BagReader::Impl {
  BagReadOptions options;
  RobotConfig robot;
  std::vector<std::unique_ptr<rosbag::Bag>> bags;
  std::map<std::string, std::string> topic_types;  // every topic of every bag
  std::string files;                                // for messages
};

BagReader::BagReader(const BagReadOptions& options, const RobotConfig& robot) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->robot = robot;
  if (options.files.empty()) throw InputError("--bag: no bag file given");
  for (const auto& f : options.files) {
    impl_->files += (impl_->files.empty() ? "" : ", ") + f;
    if (!std::filesystem::exists(f)) throw InputError(f + ": no such file");
    auto bag = std::make_unique<rosbag::Bag>();
    try {
      bag->open(f, rosbag::bagmode::Read);
    } catch (const rosbag::BagUnindexedException&) {
      throw InputError(f + ": the bag is not indexed (a recording cut short?); repair it with 'rosbag reindex " + f + "'");
    } catch (const std::exception& e) {
      throw InputError(f + ": not a readable ROS 1 bag: " + e.what());
    }
    rosbag::View all(*bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) impl_->topic_types[c->topic] = c->datatype;
    if (all.size() > 0) {
      const double b = all.getBeginTime().toSec(), e = all.getEndTime().toSec();
      contents_.start_s = impl_->bags.empty() ? b : std::min(contents_.start_s, b);
      contents_.end_s = impl_->bags.empty() ? e : std::max(contents_.end_s, e);
    }
    impl_->bags.push_back(std::move(bag));
  }

  auto topicsOfType = [&](const std::string& type) {
    std::vector<std::string> v;
    for (const auto& [topic, t] : impl_->topic_types) {
      if (t == type) v.push_back(topic);
    }
    return v;
  };
  const std::vector<std::string> ranges = topicsOfType(kRangeType), clouds = topicsOfType(kCloudType);

  // The sonar topics: those named, or those of the driver's type.
  for (const auto& t : options.sonar_topics) {
    const auto it = impl_->topic_types.find(t);
    if (it == impl_->topic_types.end()) {
      throw InputError(impl_->files + ": no topic '" + t + "' in the bag (Range topics: " + joined(ranges) +
                       "; PointCloud topics: " + joined(clouds) + ")");
    }
    if (it->second == kRangeType) {
      contents_.range_topics.push_back(t);
    } else if (it->second == kCloudType) {
      contents_.cloud_topics.push_back(t);
    } else {
      throw InputError(impl_->files + ": topic '" + t + "' is " + it->second + ", not " + kRangeType + " or " + kCloudType);
    }
  }
  if (options.driver) {
    contents_.driver = *options.driver;
    contents_.driver_reason = "given";
  } else if (!contents_.range_topics.empty() || (options.sonar_topics.empty() && !ranges.empty())) {
    contents_.driver = SonarDriver::kRange;
    contents_.driver_reason = "the bag's sensor_msgs/Range topics";
  } else {
    const std::vector<std::string>& cs = contents_.cloud_topics.empty() ? clouds : contents_.cloud_topics;
    const bool rosaria = std::any_of(cs.begin(), cs.end(), [](const std::string& t) { return lower(t).find("rosaria") != std::string::npos; });
    contents_.driver = rosaria ? SonarDriver::kRosAria : SonarDriver::kRflex;
    contents_.driver_reason = rosaria ? "a PointCloud topic under RosAria" : "PointCloud sonar topics not under RosAria";
  }
  if (options.sonar_topics.empty()) {
    if (contents_.driver == SonarDriver::kRange) {
      contents_.range_topics = ranges;
    } else {
      contents_.cloud_topics = clouds;
    }
  }
  if (contents_.range_topics.empty() && contents_.cloud_topics.empty()) {
    std::string all;
    for (const auto& [topic, type] : impl_->topic_types) all += (all.empty() ? "" : ", ") + topic + " (" + type + ")";
    throw InputError(impl_->files + ": no sonar topic for driver '" + sonarDriverName(contents_.driver) + "' (" +
                     (contents_.driver == SonarDriver::kRange ? kRangeType : kCloudType) + "); the bag holds: " +
                     (all.empty() ? "no topics" : all));
  }

  // The poses: TF, or an odometry topic.
  contents_.odom_topic = options.odom_topic;
  if (!options.odom_topic.empty()) {
    const auto it = impl_->topic_types.find(options.odom_topic);
    if (it == impl_->topic_types.end() || it->second != kOdometryType) {
      throw InputError(impl_->files + ": --odom-topic '" + options.odom_topic + "' is not a " + kOdometryType +
                       " topic of the bag (odometry topics: " + joined(topicsOfType(kOdometryType)) + ")");
    }
  } else if (!impl_->topic_types.count("/tf") && !impl_->topic_types.count("tf")) {
    const auto odoms = topicsOfType(kOdometryType);
    if (odoms.empty()) {
      throw InputError(impl_->files + ": no robot poses in the bag: no /tf topic and no " + kOdometryType + " topic");
    }
    contents_.odom_topic = odoms.front();
  }
  contents_.frames.driver = contents_.driver;
  contents_.frames.odom_frame = options.odom_frame;
  contents_.frames.base_frame = options.base_frame;
  std::vector<std::string> sonar_topics = contents_.range_topics;
  sonar_topics.insert(sonar_topics.end(), contents_.cloud_topics.begin(), contents_.cloud_topics.end());
  rosbag::View sonar_view;
  for (const auto& b : impl_->bags) sonar_view.addQuery(*b, rosbag::TopicQuery(sonar_topics));
  contents_.sonar_messages = sonar_view.size();
}

BagReader::~BagReader() = default;

BagPassStats BagReader::forEachObservation(const std::function<void(const BagObservation&)>& visit) {
  const RobotConfig& robot = impl_->robot;
  BagPassStats stats;
  SonarMessageConverter converter(robot, contents_.frames);
  tf2::BufferCore tf(ros::Duration(60.0));
  const std::set<std::string> range_topics(contents_.range_topics.begin(), contents_.range_topics.end());
  std::vector<std::string> topics = contents_.range_topics;
  topics.insert(topics.end(), contents_.cloud_topics.begin(), contents_.cloud_topics.end());
  for (const auto& [topic, type] : impl_->topic_types) {
    if (isTfTopic(topic) || isTfStaticTopic(topic)) topics.push_back(topic);
  }
  if (!contents_.odom_topic.empty()) topics.push_back(contents_.odom_topic);
  rosbag::View view;
  for (const auto& b : impl_->bags) view.addQuery(*b, rosbag::TopicQuery(topics));

  std::set<std::string> odometry_children;  // frames the odometry topic moves: TF's are ignored
  std::set<std::string> tf_frames;
  std::map<std::string, size_t> index_on_topic;

  // A sonar message waits (in bag time) until TF can give its pose, then is converted.
  struct Waiting {
    std::string topic;
    size_t index = 0;
    ros::Time stamp;
    std::string frame_id;
    sensor_msgs::Range::ConstPtr range;
    sensor_msgs::PointCloud::ConstPtr cloud;
  };
  std::deque<Waiting> waiting;

  bool lacked_pose = false;
  auto emitOne = [&](const Waiting& w, const ConvertedSonar& c) {
    BagObservation o;
    o.topic = w.topic;
    o.index = w.index;
    const mrpt::Clock::time_point t = mrpt::Clock::fromDouble(c.stamp.toSec());
    if (c.pose) {
      o.odometry = mrpt::obs::CObservationOdometry::Create();
      o.odometry->sensorLabel = "odometry";
      o.odometry->timestamp = t;
      o.odometry->odometry = mrpt::poses::CPose2D(c.pose->x, c.pose->y, c.pose->phi);
    } else if (!c.readings.empty()) {
      lacked_pose = true;
      if (stats.first_pose_error.empty()) stats.first_pose_error = c.pose_error;
    }
    o.range = mrpt::obs::CObservationRange::Create();
    o.range->sensorLabel = "sonar";
    o.range->timestamp = t;
    o.range->minSensorDistance = static_cast<float>(robot.range.min_m);
    o.range->maxSensorDistance = static_cast<float>(robot.range.max_m);
    o.range->sensorConeApperture = static_cast<float>(2.0 * robot.beam.main_lobe_half_angle_rad);
    for (const MessageReading& r : c.readings) {
      if (r.index < 0) {
        ++o.unknown_sensor_readings;
        continue;
      }
      const SonarMount& m = robot.sonars[r.index];
      mrpt::obs::CObservationRange::TMeasurement meas;
      meas.sensorID = static_cast<uint16_t>(m.id);
      meas.sensorPose = mrpt::math::TPose3D(m.x_m, m.y_m, 0.0, m.yaw_rad, 0.0, 0.0);
      double range = r.range_m;
      if (std::isinf(range)) range = range > 0 ? robot.range.max_m : robot.range.min_m;  // REP 117 -> rawlog
      meas.sensedDistance = static_cast<float>(range);
      o.range->sensedData.push_back(meas);
    }
    visit(o);
  };
  auto emit = [&](const Waiting& w) {
    std::vector<ConvertedSonar> converted;
    try {
      if (w.range) {
        sensor_msgs::Range r = *w.range;
        r.header.stamp = w.stamp;
        converted.push_back(converter.range(r, tf));
      } else {
        sensor_msgs::PointCloud p = *w.cloud;
        p.header.stamp = w.stamp;
        converted = converter.cloud(w.topic, p, tf);
      }
    } catch (const MalformedMessageError& e) {
      throw DamagedInputError(impl_->files + ": topic " + w.topic + ", message " + std::to_string(w.index) + ": " + e.what(),
                              stats.messages);
    }
    ++stats.messages;
    lacked_pose = false;
    for (const ConvertedSonar& c : converted) emitOne(w, c);
    if (lacked_pose) ++stats.without_pose;
  };
  auto release = [&](const ros::Time& now, bool all) {
    while (!waiting.empty()) {
      const Waiting& w = waiting.front();
      // In seconds, not ros::Duration: stamps decades apart are out of a Duration's range.
      if (!all && now.toSec() - w.stamp.toSec() < impl_->options.tf_wait_s && !converter.posesReady(tf, w.frame_id, w.stamp)) break;
      emit(w);
      waiting.pop_front();
    }
  };

  // A transform into the buffer, or counted as refused (see BagPassStats::transforms_refused).
  auto store = [&](const geometry_msgs::TransformStamped& t, const char* authority, bool is_static, const ros::Time& received) {
    bool stored = false;
    if (is_static || t.header.stamp.toSec() <= received.toSec() + kMaxTransformLead_s) {
      try {
        stored = tf.setTransform(t, authority, is_static);  // tf2 refuses NaN and empty frames, and says so
      } catch (const std::exception&) {  // a stamp at the end of ros::Time
      }
    }
    if (!stored) ++stats.transforms_refused;
  };

  size_t record = 0;
  try {
    for (const rosbag::MessageInstance& m : view) {
      ++record;
      const std::string& topic = m.getTopic();
      const ros::Time received = m.getTime();
      if (isTfTopic(topic) || isTfStaticTopic(topic)) {
        const auto msg = m.instantiate<tf2_msgs::TFMessage>();
        if (!msg) continue;
        for (const auto& t : msg->transforms) {
          tf_frames.insert(t.header.frame_id);
          tf_frames.insert(t.child_frame_id);
          if (odometry_children.count(t.child_frame_id)) continue;
          store(t, "bag", isTfStaticTopic(topic), received);
        }
      } else if (topic == contents_.odom_topic) {
        const auto msg = m.instantiate<nav_msgs::Odometry>();
        if (!msg) continue;
        geometry_msgs::TransformStamped t;
        t.header = msg->header;
        if (t.header.stamp.isZero()) t.header.stamp = received;
        t.child_frame_id = msg->child_frame_id.empty() ? converter.baseFrameFor("") : msg->child_frame_id;
        t.transform.translation.x = msg->pose.pose.position.x;
        t.transform.translation.y = msg->pose.pose.position.y;
        t.transform.translation.z = msg->pose.pose.position.z;
        t.transform.rotation = msg->pose.pose.orientation;
        odometry_children.insert(t.child_frame_id);
        store(t, "odometry", false, received);
      } else {
        Waiting w;
        w.topic = topic;
        w.index = index_on_topic[topic]++;
        if (range_topics.count(topic)) {
          w.range = m.instantiate<sensor_msgs::Range>();
          if (!w.range) continue;
          w.stamp = w.range->header.stamp;
          w.frame_id = w.range->header.frame_id;
        } else {
          w.cloud = m.instantiate<sensor_msgs::PointCloud>();
          if (!w.cloud) continue;
          w.stamp = w.cloud->header.stamp;
          w.frame_id = w.cloud->header.frame_id;
        }
        if (w.stamp.isZero()) {  // the rflex B21 driver leaves its clouds unstamped
          w.stamp = received;
          ++stats.zero_stamps;
        }
        waiting.push_back(std::move(w));
      }
      release(received, false);
    }
  } catch (const DamagedInputError&) {
    throw;
  } catch (const std::exception& e) {
    throw DamagedInputError(impl_->files + ": cannot be read on after record " + std::to_string(record) + ": " + e.what(),
                            stats.messages);
  }
  release(ros::Time(), true);

  stats.unfit_points = converter.unfitPoints();
  stats.duplicate_points = converter.duplicatePoints();
  stats.repeated_readings = converter.repeatedReadings();
  stats.frames_taken_as_base = converter.framesTakenAsBase();
  if (stats.messages > 0 && stats.without_pose == stats.messages) {
    std::vector<std::string> frames(tf_frames.begin(), tf_frames.end());
    throw InputError(impl_->files + ": no robot pose for any of the " + std::to_string(stats.messages) +
                     " sonar messages: " + stats.first_pose_error + ". TF frames in the bag: " + joined(frames) +
                     "; name the frames with --odom-frame and --base-frame, or give --odom-topic");
  }
  return stats;
}

}  // namespace sonar_nn
