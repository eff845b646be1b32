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
#include <fstream>
#include <map>
#include <set>
#include <vector>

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

// ROS's record header parser (ros::Header::parse, which rosbag calls for every record) copies
// each field by the length the field claims without checking it against the header it is in,
// and rosbag jumps to the positions the bag's index gives: a damaged length or position reads
// past a buffer. So before rosbag opens a bag, the file is walked here: every record header (and
// those in uncompressed chunks) must hold its fields, no record may run past the file's end,
// and the index's positions (the index section, each chunk, each message in an uncompressed
// chunk) must be records the walk found. A recording cut short before its index was written is
// left to rosbag, which says the bag needs reindexing; what compressed chunks hold is rosbag's
// to decompress and check.
class RecordWalker {
 public:
  explicit RecordWalker(const std::string& file) : file_(file) {}

  void walkFile() {
    std::ifstream in(file_, std::ios::binary);
    char magic[13];
    if (!in.read(magic, sizeof magic) || std::string(magic, sizeof magic) != "#ROSBAG V2.0\n") return;  // rosbag's to refuse
    in.seekg(0, std::ios::end);
    const uint64_t size = static_cast<uint64_t>(in.tellg());
    uint64_t at = sizeof magic, index_pos = 0;
    bool have_index_pos = false, cut_short = false;
    std::set<uint64_t> records, chunks;
    std::set<uint32_t> chunk_records;  // inside the last uncompressed chunk
    bool last_chunk_readable = false;
    std::vector<std::pair<uint64_t, uint64_t>> chunk_positions;  // chunk info record, the chunk it names
    std::string header;
    while (at + 4 <= size) {
      in.seekg(static_cast<std::streamoff>(at));
      const uint32_t header_len = readLength(in);
      if (at + 4 + header_len + 4 > size) {
        cut_short = true;
        break;
      }
      header.resize(header_len);
      in.read(header.data(), header_len);
      checkHeader(header, at);
      const uint32_t data_len = readLength(in);
      const uint64_t data_at = at + 4 + header_len + 4;
      if (data_at + data_len > size) {
        cut_short = true;
        break;
      }
      records.insert(at);
      const std::string op = field(header, "op");
      std::string data;
      if (op == "\x03") {  // the bag header
        index_pos = number(field(header, "index_pos"), at, "index_pos");
        have_index_pos = true;
      } else if (op == "\x05") {  // a chunk
        chunks.insert(at);
        last_chunk_readable = field(header, "compression") == "none";
        chunk_records.clear();
        if (last_chunk_readable) {
          data.assign(data_len, '\0');
          in.read(data.data(), data_len);
          walkChunk(data, data_at, chunk_records);
        }
      } else if (op == "\x04" && last_chunk_readable) {  // the index of the chunk before it
        data.assign(data_len, '\0');
        in.read(data.data(), data_len);
        for (size_t k = 8; k + 4 <= data.size(); k += 12) {
          if (!chunk_records.count(lengthAt(data, k))) damaged(at, "the index names a message where its chunk has none");
        }
      } else if (op == "\x06") {  // chunk info
        chunk_positions.emplace_back(at, number(field(header, "chunk_pos"), at, "chunk_pos"));
      }
      at = data_at + data_len;
    }
    if (cut_short) {
      // A recording cut short has no index yet (index_pos 0) or one past the file's end:
      // rosbag says it needs reindexing. An index inside the file with a record running past
      // the end is damage, and rosbag would read past its buffers.
      if (have_index_pos && index_pos != 0 && index_pos < size) damaged(at, "it runs past the end of the file");
      return;
    }
    if (have_index_pos && index_pos != 0 && !records.count(index_pos)) damaged(13, "its index_pos names no record");
    for (const auto& [info, chunk] : chunk_positions) {
      if (!chunks.count(chunk)) damaged(info, "chunk_pos names no chunk");
    }
  }

 private:
  static uint32_t readLength(std::istream& in) {
    std::string b(4, '\0');
    in.read(b.data(), 4);
    return lengthAt(b, 0);
  }
  static uint32_t lengthAt(const std::string& s, size_t at) {
    const auto* b = reinterpret_cast<const unsigned char*>(s.data() + at);
    return static_cast<uint32_t>(b[0]) | static_cast<uint32_t>(b[1]) << 8 | static_cast<uint32_t>(b[2]) << 16 |
           static_cast<uint32_t>(b[3]) << 24;
  }
  uint64_t number(const std::string& v, uint64_t record_at, const char* name) const {
    if (v.size() != 8) damaged(record_at, std::string(name) + " is not 8 bytes");
    uint64_t n = 0;
    for (int k = 7; k >= 0; --k) n = n << 8 | static_cast<unsigned char>(v[k]);
    return n;
  }

  // Every field of a record header fits it and is name=value.
  void checkHeader(const std::string& h, uint64_t record_at) const {
    size_t at = 0;
    while (at < h.size()) {
      if (at + 4 > h.size()) damaged(record_at, "a field length runs past the record header");
      const uint32_t len = lengthAt(h, at);
      if (len > h.size() - at - 4) {
        damaged(record_at, "a header field claims " + std::to_string(len) + " bytes, its header has " +
                               std::to_string(h.size() - at - 4) + " left");
      }
      if (h.find('=', at + 4) >= at + 4 + len) damaged(record_at, "a header field without '='");
      at += 4 + len;
    }
  }

  static std::string field(const std::string& h, const std::string& name) {
    size_t at = 0;
    while (at + 4 <= h.size()) {
      const uint32_t len = lengthAt(h, at);
      if (h.compare(at + 4, name.size() + 1, name + "=") == 0) return h.substr(at + 4 + name.size() + 1, len - name.size() - 1);
      at += 4 + len;
    }
    return "";
  }

  // The records inside an uncompressed chunk (connections and messages), by their offsets.
  void walkChunk(const std::string& data, uint64_t data_at, std::set<uint32_t>& starts) const {
    size_t at = 0;
    while (at + 4 <= data.size()) {
      const uint32_t header_len = lengthAt(data, at);
      if (header_len > data.size() - at - 4) damaged(data_at + at, "a record header runs past its chunk");
      checkHeader(data.substr(at + 4, header_len), data_at + at);
      const size_t data_len_at = at + 4 + header_len;
      if (data_len_at + 4 > data.size()) damaged(data_at + at, "a record runs past its chunk");
      const uint32_t data_len = lengthAt(data, data_len_at);
      if (data_len > data.size() - data_len_at - 4) damaged(data_at + at, "a record's data runs past its chunk");
      starts.insert(static_cast<uint32_t>(at));
      at = data_len_at + 4 + data_len;
    }
  }

  [[noreturn]] void damaged(uint64_t record_at, const std::string& what) const {
    throw InputError(file_ + ": a damaged bag: the record at byte " + std::to_string(record_at) + ": " + what);
  }

  std::string file_;
};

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
    RecordWalker(f).walkFile();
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
    if (!storeTransform(tf, t, authority, is_static, received).empty()) ++stats.transforms_refused;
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
