// mapper_node: live sonar mapping from sensor_msgs/Range (or the rflex driver's PointCloud)
// and TF, or replay of a rawlog; publishes the map like gmapping does.
#include <cmath>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <map_msgs/SaveMap.h>
#include <nav_msgs/GetMap.h>
#include <nav_msgs/MapMetaData.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <tf2/utils.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <future>
#include <map>
#include <memory>
#include <sstream>

#include "msg_conversion.h"
#include "sonar_nn_mapping/ros/message_builders.h"
#include "sonar_nn_mapping/ros/sonar_messages.h"
#include "rawlog_player.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/io/map_files.h"
#include "sonar_nn_mapping/mapping/map_raster.h"
#include "sonar_nn_mapping/mapping/pose_graph.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn::ros_bridge {
namespace {

/// Every parameter, with its one default.
struct MapperParams {
  std::string robot_config;  // empty: the shipped params/b21.yaml
  std::string model = "mlp";
  std::string nn_model;      // empty: the shipped params/b21_mlp.yaml
  double occlusion_log_odds = -1.0;  // < 0: the sensor model's default; 0: off
  int footprint_clearing = -1;       // < 0: the sensor model's default; 0: off; 1: on
  double explain_away = -1.0;        // < 0: the sensor model's default (0.3 for mlp); 0: off
  std::vector<std::string> range_topics{"sonar"};
  std::vector<std::string> sonar_cloud_topics;
  std::string driver;      // range, rflex or rosaria; empty: rflex with cloud topics, else range
  std::string base_frame;  // empty: the driver's (base_link; rflex: the cloud's own frame)
  std::string odom_frame = "odom";
  double resolution = 0.05;
  double map_size = 40.0;  // square map centred on the odometry origin, metres
  double map_update_interval = 2.0;
  bool publish_local_map = false;
  int queue_size = 200;
  double tf_timeout = 0.05;
  // pose correction (REP 105: map -> odom)
  bool correct_odometry = false;
  std::string map_frame = "map";
  double transform_publish_period = 0.05;
  std::vector<double> correction_noise;  // a1..a4; empty: the core's defaults
  double correction_weight = -1.0;       // < 0: the core's default
  int correction_window = 0;             // 0: the core's default
  int correction_lag = -1;               // < 0: the core's default
  // with correct_odometry: the pose graph instead of the ring-by-ring matcher
  bool pose_graph = false;
  int graph_interval = 45;  // rings between two runs of the graph (one sub-map's worth)
  // replay
  std::string rawlog_file;
  double rate = 0.0;  // replay speed factor; 0 = as fast as possible
  bool publish_replay = true;
  bool publish_clock = false;
};

template <typename T>
void param(ros::NodeHandle& pnh, const std::string& name, T& value) {
  pnh.param(name, value, value);
}

// A list parameter, given as a YAML list (launch files, rosparam) or as text: rosrun's
// `_name:=[a, b]` arrives as the string "[a, b]"; "a,b" and "[]" work too.
void param(ros::NodeHandle& pnh, const std::string& name, std::vector<std::string>& value) {
  if (pnh.getParam(name, value)) return;
  std::string text;
  if (!pnh.getParam(name, text)) return;
  value.clear();
  std::string item;
  for (char ch : text + ",") {
    if (ch == '[' || ch == ']' || ch == ' ' || ch == '\'' || ch == '"') continue;
    if (ch == ',') {
      if (!item.empty()) value.push_back(item);
      item.clear();
    } else {
      item += ch;
    }
  }
}

MapperParams readParams(ros::NodeHandle& pnh) {
  MapperParams p;
  param(pnh, "robot_config", p.robot_config);
  param(pnh, "model", p.model);
  param(pnh, "nn_model", p.nn_model);
  param(pnh, "occlusion_log_odds", p.occlusion_log_odds);
  param(pnh, "footprint_clearing", p.footprint_clearing);
  param(pnh, "explain_away", p.explain_away);
  param(pnh, "range_topics", p.range_topics);
  param(pnh, "sonar_cloud_topics", p.sonar_cloud_topics);
  param(pnh, "base_frame", p.base_frame);
  param(pnh, "odom_frame", p.odom_frame);
  param(pnh, "resolution", p.resolution);
  param(pnh, "map_size", p.map_size);
  param(pnh, "map_update_interval", p.map_update_interval);
  param(pnh, "publish_local_map", p.publish_local_map);
  param(pnh, "queue_size", p.queue_size);
  param(pnh, "tf_timeout", p.tf_timeout);
  param(pnh, "driver", p.driver);
  param(pnh, "correct_odometry", p.correct_odometry);
  param(pnh, "map_frame", p.map_frame);
  param(pnh, "transform_publish_period", p.transform_publish_period);
  pnh.getParam("correction_noise", p.correction_noise);
  param(pnh, "correction_weight", p.correction_weight);
  param(pnh, "correction_window", p.correction_window);
  param(pnh, "correction_lag", p.correction_lag);
  param(pnh, "pose_graph", p.pose_graph);
  param(pnh, "graph_interval", p.graph_interval);
  param(pnh, "rawlog_file", p.rawlog_file);
  param(pnh, "rate", p.rate);
  param(pnh, "publish_replay", p.publish_replay);
  param(pnh, "publish_clock", p.publish_clock);
  return p;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s.empty() ? "(none)" : s;
}

// TF as tf2_ros::TransformListener takes it (/tf and /tf_static on a thread of their own, the
// buffer cleared when ROS time jumps back, as when a bag loops), except that no transform can
// stop the node or the map:
//  - tf2 throws std::runtime_error, which the listener lets through, for a stamp near the end
//    of ros::Time;
//  - a transform stamped far ahead of ROS time is refused (kMaxTransformLead_s says why).
// Every transform refused is counted and warned about.
class TfIntake {
 public:
  explicit TfIntake(tf2_ros::Buffer& buffer) : buffer_(buffer), spinner_(1, &queue_) {
    nh_.setCallbackQueue(&queue_);
    tf_sub_ = nh_.subscribe("/tf", 100, &TfIntake::onTf, this);
    static_sub_ = nh_.subscribe("/tf_static", 100, &TfIntake::onTfStatic, this);
    spinner_.start();
  }
  ~TfIntake() { spinner_.stop(); }
  size_t refused() const { return refused_; }

 private:
  // Message events, not bare messages: the publisher's name is TF's authority.
  void onTf(const ros::MessageEvent<const tf2_msgs::TFMessage>& event) { take(event, false); }
  void onTfStatic(const ros::MessageEvent<const tf2_msgs::TFMessage>& event) { take(event, true); }
  void take(const ros::MessageEvent<const tf2_msgs::TFMessage>& event, bool is_static) {
    const ros::Time now = ros::Time::now();
    if (now < last_update_) {
      ROS_WARN("mapper_node: ROS time jumped back by %.3f s; clearing the TF buffer", (last_update_ - now).toSec());
      buffer_.clear();
    }
    last_update_ = now;
    const auto& header = event.getConnectionHeader();
    const auto caller = header.find("callerid");
    const std::string authority = caller == header.end() ? "unknown" : caller->second;
    for (const auto& t : event.getConstMessage()->transforms) {
      const std::string why = storeTransform(buffer_, t, authority, is_static, now);
      if (!why.empty()) {
        ++refused_;
        ROS_WARN_THROTTLE(5.0, "mapper_node: transform %s -> %s at %u.%09u refused: %s (%zu so far)", t.header.frame_id.c_str(),
                          t.child_frame_id.c_str(), t.header.stamp.sec, t.header.stamp.nsec, why.c_str(), refused_.load());
      }
    }
  }

  tf2_ros::Buffer& buffer_;
  ros::NodeHandle nh_;
  ros::CallbackQueue queue_;
  ros::AsyncSpinner spinner_;
  ros::Subscriber tf_sub_, static_sub_;
  ros::Time last_update_;
  std::atomic<size_t> refused_{0};
};

class MapperNode {
 public:
  MapperNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh), p_(readParams(pnh)), tf_intake_(tf_) {
    checkLiveSensorModel(p_.model, "~model");
    if (!(p_.resolution > 0) || !(p_.map_size > 0)) throw InputError("~resolution and ~map_size must be > 0");
    if (p_.queue_size < 1) throw InputError("~queue_size must be >= 1");
    if (!std::isfinite(p_.occlusion_log_odds)) throw InputError("~occlusion_log_odds must be a number (0: off; negative: the model's default)");
    robot_ = loadRobotConfig(givenOrShipped(p_.robot_config, kShippedRobotFile));
    const double h = p_.map_size / 2;
    map_ = std::make_unique<SonarGridMap>(-h, h, -h, h, static_cast<float>(p_.resolution));
    ModelSettings settings;
    settings.occlusion_log_odds = p_.occlusion_log_odds;
    if (p_.footprint_clearing > 1) throw InputError("~footprint_clearing must be 1 (on), 0 (off) or negative (the model's default)");
    settings.footprint_clearing = p_.footprint_clearing < 0 ? -1 : p_.footprint_clearing;
    if (!std::isfinite(p_.explain_away)) throw InputError("~explain_away must be a number (0: off; negative: the model's default)");
    settings.explain_away = p_.explain_away;  // negative: the default
    settings_ = settings;
    map_->configure(robot_, makeInserter(p_.model, robot_, p_.nn_model, LocalMapGeometry{}, nullptr, settings));
    if (p_.pose_graph && !p_.correct_odometry) throw InputError("~pose_graph corrects odometry: set ~correct_odometry:=true as well");
    if (p_.correct_odometry) {
      if (!(p_.transform_publish_period > 0)) throw InputError("~transform_publish_period must be > 0");
      if (p_.map_frame.empty() || p_.map_frame == p_.odom_frame) throw InputError("~map_frame must be set and differ from ~odom_frame");
    }
    if (p_.correct_odometry && p_.pose_graph) {
      if (p_.graph_interval < 1) throw InputError("~graph_interval must be >= 1 (rings between two runs of the pose graph)");
      if (!p_.correction_noise.empty() || p_.correction_weight >= 0.0 || p_.correction_window > 0 || p_.correction_lag >= 0)
        ROS_WARN("mapper_node: ~correction_noise, ~correction_weight, ~correction_window and ~correction_lag set the matcher; "
                 "with ~pose_graph they are not used (the graph estimates the odometry noise from the run)");
      // The map fused at odometry's poses (map_) takes the readings in; the published map is
      // made at the graph's poses.
      corrected_ = makeCorrectedMap();
      map_->setRingObserver([this](const SonarRing& ring) { onGraphRing(ring); });
    } else if (p_.correct_odometry) {
      PoseCorrectionOptions c;
      if (!p_.correction_noise.empty()) {
        if (p_.correction_noise.size() != 4) throw InputError("~correction_noise: give four numbers [a1, a2, a3, a4]");
        for (size_t k = 0; k < 4; ++k) {
          if (!(p_.correction_noise[k] >= 0.0)) throw InputError("~correction_noise: each of a1..a4 must be >= 0");
          c.odometry_noise[k] = p_.correction_noise[k];
        }
      }
      if (p_.correction_weight >= 0.0) c.score_weight = p_.correction_weight;
      if (p_.correction_window > 0) c.window_rings = p_.correction_window;
      if (p_.correction_lag >= 0) c.lag_rings = p_.correction_lag;
      map_->setPoseCorrector(std::make_unique<PoseCorrector>(makeLearnedModel(robot_, p_.nn_model), c));
      map_->setRingObserver([this](const SonarRing& ring) { last_ring_time_ = ring.time_s; });
    }
    SonarFrames frames;
    frames.driver = p_.driver.empty() ? (p_.sonar_cloud_topics.empty() ? SonarDriver::kRange : SonarDriver::kRflex)
                                      : parseSonarDriver(p_.driver, "~driver");
    frames.odom_frame = p_.odom_frame;
    frames.base_frame = p_.base_frame;
    converter_ = std::make_unique<SonarMessageConverter>(robot_, frames);
    logParams();

    map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    meta_pub_ = nh_.advertise<nav_msgs::MapMetaData>("map_metadata", 1, true);
    if (p_.publish_local_map) local_pub_ = pnh_.advertise<nav_msgs::OccupancyGrid>("local_map", 1);
    get_map_srv_ = nh_.advertiseService("dynamic_map", &MapperNode::onGetMap, this);
    save_map_srv_ = pnh_.advertiseService("save_map", &MapperNode::onSaveMap, this);
    timer_ = nh_.createWallTimer(ros::WallDuration(p_.map_update_interval), [this](const ros::WallTimerEvent&) {
      if (corrected_) guarded("pose graph", [&] { pollGraph(); });  // a run may end while no ring comes
      publishMap();
    });
    if (p_.correct_odometry) {
      pose_pub_ = pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
      tf_timer_ = nh_.createTimer(ros::Duration(p_.transform_publish_period), [this](const ros::TimerEvent&) { publishMapToOdom(); });
      publishMapToOdom();
    }

    if (p_.rawlog_file.empty()) {
      for (const auto& t : p_.range_topics) {
        subs_.push_back(nh_.subscribe<sensor_msgs::Range>(t, p_.queue_size, &MapperNode::onRange, this));
      }
      for (const auto& t : p_.sonar_cloud_topics) {
        subs_.push_back(nh_.subscribe(t, p_.queue_size, &MapperNode::onCloud, this));
      }
    }
    publishMap();
  }

  /// Replay mode: plays the rawlog through the same replay as `sonar_nn map`, publishing
  /// what it plays, then keeps serving the map.
  void replay() {
    ROS_INFO("mapper_node: replaying %s", p_.rawlog_file.c_str());
    RawlogPlayer::Options o;
    o.rate = p_.rate;
    o.publish_clock = p_.publish_clock;
    o.publish_messages = p_.publish_replay;
    o.odom_frame = p_.odom_frame;
    o.base_frame = p_.base_frame;
    RawlogPlayer player(nh_, o);
    const std::string error = player.play(p_.rawlog_file, *map_);
    if (!error.empty()) ROS_ERROR("mapper_node: %s; the map holds what was read before it", error.c_str());
    if (corrected_) {
      // The graph once more over the whole log, and its map served.
      if (graph_run_.valid()) adoptGraphRun();
      if (rings_.size() > graph_rings_) {
        startGraphRun();
        adoptGraphRun();
      }
      publishCorrectedPoseIfNew();
    }
    publishMap();
    ROS_INFO("mapper_node: replay done: %s; serving the map", describeStats(map_->stats()).c_str());
  }

  bool replayMode() const { return !p_.rawlog_file.empty(); }

  /// The counts at the end (the node stops on SIGINT): what was used and what was refused.
  void logFinalStats() const {
    // stdout: ROS logging is shut down with the node.
    std::printf("mapper_node: at shutdown: %s; %zu messages without a pose (no TF), %zu messages refused, %zu transforms refused\n",
                describeStats(map_->stats()).c_str(), dropped_no_tf_, callback_errors_, tf_intake_.refused());
    std::fflush(stdout);
  }

 private:
  std::string occlusionText() const {
    const auto* local = dynamic_cast<const LocalMapInserter*>(&map_->inserter());
    if (!local || local->occlusionLogOdds() <= 0.0) return "0 (off)";
    return shortNumber(local->occlusionLogOdds());
  }
  static std::string shortNumber(double value) {  // 2.5, not std::to_string's 2.500000
    std::ostringstream text;
    text << value;
    return text.str();
  }
  std::string clearingText() const {
    const auto* local = dynamic_cast<const LocalMapInserter*>(&map_->inserter());
    return local && local->footprintClearing() ? "on" : "off";
  }
  std::string explainText() const {
    const auto* local = dynamic_cast<const LocalMapInserter*>(&map_->inserter());
    if (!local || local->explainAwayStrength() <= 0.0) return "0 (off)";
    return shortNumber(local->explainAwayStrength());
  }
  void logParams() const {
    std::ostringstream s;
    s << "mapper_node parameters:\n  robot_config: " << robot_.source << " (" << robot_.sonars.size() << " sonars)"
      << "\n  model: " << p_.model << "\n  nn_model: " << (p_.nn_model.empty() ? shippedNetworkFor(robot_.name) : givenOrShipped(p_.nn_model, kShippedNetworkFile))
      << "\n  occlusion_log_odds: " << occlusionText() << "\n  footprint_clearing: " << clearingText()
      << "\n  explain_away: " << explainText()
      << "\n  range_topics: " << join(p_.range_topics) << "\n  sonar_cloud_topics: " << join(p_.sonar_cloud_topics)
      << "\n  driver: " << sonarDriverName(converter_->frames().driver)
      << "\n  base_frame: " << converter_->baseFrameFor("") << (converter_->frames().driver == SonarDriver::kRflex ? " (rflex clouds: their own frame)" : "")
      << "\n  odom_frame: " << p_.odom_frame << "\n  resolution: " << p_.resolution
      << "\n  map_size: " << p_.map_size << "\n  map_update_interval: " << p_.map_update_interval
      << "\n  publish_local_map: " << p_.publish_local_map << "\n  queue_size: " << p_.queue_size
      << "\n  tf_timeout: " << p_.tf_timeout << "\n  correct_odometry: " << p_.correct_odometry
      << (p_.correct_odometry ? "\n  map_frame: " + p_.map_frame + "\n  transform_publish_period: " + std::to_string(p_.transform_publish_period) +
                                      (p_.pose_graph ? "\n  pose_graph: true\n  graph_interval: " + std::to_string(p_.graph_interval)
                                                     : "\n  pose_graph: false\n  correction_lag: " +
                                                           std::to_string(map_->poseCorrector() ? map_->poseCorrector()->options().lag_rings : 0))
                                : std::string())
      << "\n  rawlog_file: " << (p_.rawlog_file.empty() ? "(none: live mapping)" : p_.rawlog_file) << "\n  rate: " << p_.rate
      << "\n  publish_replay: " << p_.publish_replay << "\n  publish_clock: " << p_.publish_clock;
    ROS_INFO("%s", s.str().c_str());
  }

  // Gives TF a moment (~tf_timeout, wall time) for the transforms a message at `stamp` needs.
  void waitForTf(const std::string& frame_id, const ros::Time& stamp) {
    // A wall-clock bound: on a bag's clock (use_sim_time) time stands still when the bag
    // ends, and a wait measured in ROS time would never end.
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(p_.tf_timeout);
    while (!converter_->posesReady(tf_, frame_id, stamp) && ros::WallTime::now() < deadline) ros::WallDuration(0.002).sleep();
  }

  // Offers a converted message's readings to the map: the same interpretation as a
  // rawlog's or a bag's reading (SonarGridMap::offerReading).
  void offer(const ConvertedSonar& c) {
    if (!c.pose && !c.readings.empty()) {
      ++dropped_no_tf_;
      ROS_WARN_THROTTLE(5.0, "mapper_node: %s; dropping readings (%zu messages so far)", c.pose_error.c_str(), dropped_no_tf_);
    }
    for (const auto& r : c.readings) {
      if (r.index < 0) {
        ROS_WARN_THROTTLE(5.0, "mapper_node: a frame matches no sonar of %s; ignoring it", robot_.name.c_str());
      }
      map_->offerReading(r.index, r.range_m, c.pose, c.stamp.toSec());
    }
    publishCorrectedPoseIfNew();
  }

  // The map frame: where the map and the corrected pose live (odom when not correcting).
  const std::string& mapFrame() const { return p_.correct_odometry ? p_.map_frame : p_.odom_frame; }

  // REP 105: map -> odom, the correction, stamped a period ahead as gmapping does, so that
  // a lookup at "now" finds it between two broadcasts.
  void publishMapToOdom() {
    const PoseCorrector* c = map_->poseCorrector();
    if (!c && !corrected_) return;
    const ros::Time stamp = ros::Time::now() + ros::Duration(p_.transform_publish_period);
    tf_broadcaster_.sendTransform(planarTransform(p_.map_frame, p_.odom_frame, corrected_ ? map_to_odom_ : c->mapToOdom(), stamp));
  }

  // --- The pose graph (~pose_graph) -------------------------------------------------------
  // Every ring is kept at odometry's pose. Every ~graph_interval rings the graph runs over all
  // of them on a worker thread (the sub-maps, matches and optimisation of `sonar_nn map
  // --pose-graph`, and the map made again at its poses); when it is done its map replaces the
  // published one, the rings that came meanwhile are fused into it, and map -> odom becomes
  // the last placed ring's correction. Between runs each ring is fused at map -> odom (+) its
  // odometry pose, as gmapping does between its updates.
  struct GraphRun {
    PoseGraphResult result;
    std::unique_ptr<SonarGridMap> map;
    size_t rings = 0;  // it placed the first `rings` of rings_
    double seconds = 0.0;
  };

  std::unique_ptr<SonarGridMap> makeCorrectedMap() const {
    const double h = p_.map_size / 2;
    auto m = std::make_unique<SonarGridMap>(-h, h, -h, h, static_cast<float>(p_.resolution));
    m->configure(robot_, makeInserter(p_.model, robot_, p_.nn_model, LocalMapGeometry{}, nullptr, settings_));
    return m;
  }

  void onGraphRing(const SonarRing& ring) {
    rings_.push_back(ring);
    SonarRing corrected = ring;
    corrected.pose = compose(map_to_odom_, ring.pose);
    corrected_->insertRing(corrected);
    last_ring_time_ = ring.time_s;
    pollGraph();
    publishCorrectedPoseIfNew();  // also while replaying a rawlog
  }

  // Adopts a finished run, and starts the next once ~graph_interval rings have come since the
  // last began.
  void pollGraph() {
    if (graph_run_.valid() && graph_run_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) adoptGraphRun();
    if (!graph_run_.valid() && rings_.size() >= 2 && rings_.size() >= graph_started_at_ + static_cast<size_t>(p_.graph_interval))
      startGraphRun();
  }

  void startGraphRun() {
    // The worker has copies and inserters of its own: nothing it touches is the node's.
    std::vector<SonarRing> rings = rings_;
    // The sub-maps are the learned model's with its defaults (as `sonar_nn map --pose-graph`),
    // the map the node's model.
    std::shared_ptr<RingInserter> learned = makeInserter("mlp", robot_, p_.nn_model, LocalMapGeometry{});
    std::unique_ptr<SonarGridMap> map = makeCorrectedMap();
    graph_started_at_ = rings.size();
    graph_run_ = std::async(std::launch::async, [rings = std::move(rings), learned, map = std::move(map), robot = robot_,
                                                 options = graph_options_]() mutable {
      const auto start = std::chrono::steady_clock::now();
      GraphRun run;
      run.result = optimiseTrajectory(rings, *learned, robot, options);
      insertRingsAt(rings, run.result.poses, *map);
      run.map = std::move(map);
      run.rings = rings.size();
      run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return run;
    });
  }

  // Waits for the run in progress and makes its map and correction the node's.
  void adoptGraphRun() {
    GraphRun run;
    try {
      run = graph_run_.get();
    } catch (const std::exception& e) {
      ++callback_errors_;
      ROS_ERROR("mapper_node: the pose graph failed: %s; the map and map -> odom stay as they were", e.what());
      return;
    }
    const PoseGraphResult& r = run.result;
    corrected_ = std::move(run.map);
    graph_rings_ = run.rings;
    graph_noise_ = r.odometry_noise;
    map_to_odom_ = compose(r.poses.back(), inverse(rings_[run.rings - 1].pose));
    for (size_t k = run.rings; k < rings_.size(); ++k) {
      SonarRing ring = rings_[k];
      ring.pose = compose(map_to_odom_, ring.pose);
      corrected_->insertRing(ring);
    }
    char bias[160] = "";
    if (r.bias_rounds > 0) {
      std::snprintf(bias, sizeof bias, "; odometry's systematic error fitted (turns %.2f%% long, %.2f deg/m) and corrected",
                    100.0 * r.bias_applied.rotation_scale, r.bias_applied.drift_rad_per_m * 180.0 / M_PI);
    }
    ROS_INFO("mapper_node: pose graph over %zu rings in %.2f s: %d sub-maps of %d rings, %d + %d matches, %d headings, %d planes, "
             "odometry noise %.2g%s%s; map -> odom (%.3f m, %.3f m, %.2f deg)",
             run.rings, run.seconds, r.submaps, r.submap_rings, r.sequential_matches, r.loop_matches, r.direction_matches,
             r.plane_matches, r.odometry_noise[0], bias, r.consistency.kept_odometry ? "; odometry's poses stand (consistency check)" : "",
             map_to_odom_.x, map_to_odom_.y, map_to_odom_.phi * 180.0 / M_PI);
    last_pose_ring_ = 0;  // the current pose moved: published anew
    publishMapToOdom();
  }

  // The corrected pose's covariance: the graph's floor (a match's error; PoseGraphOptions::
  // min_sigma_*) and odometry's since the last ring the graph placed, under the noise it used.
  Eigen::Matrix3d graphPoseCovariance() const {
    Eigen::Matrix3d cov = Eigen::Vector3d(graph_options_.min_sigma_xy_m * graph_options_.min_sigma_xy_m,
                                          graph_options_.min_sigma_xy_m * graph_options_.min_sigma_xy_m,
                                          graph_options_.min_sigma_phi_rad * graph_options_.min_sigma_phi_rad)
                              .asDiagonal();
    const size_t from = graph_rings_ > 0 ? graph_rings_ - 1 : 0;
    if (rings_.size() > from + 1) {
      PoseGraphOptions o = graph_options_;
      o.odometry_noise = graph_noise_;
      Pose2 rel;
      Eigen::Matrix3d since;
      odometryBetween(rings_, static_cast<int>(from), static_cast<int>(rings_.size() - 1), o, rel, since);
      // From the frame of ring `from` to the map's.
      const double phi = compose(map_to_odom_, rings_[from].pose).phi, c = std::cos(phi), s = std::sin(phi);
      Eigen::Matrix3d j = Eigen::Matrix3d::Identity();
      j.topLeftCorner<2, 2>() << c, -s, s, c;
      cov += j * since * j.transpose();
    }
    return cov;
  }

  void publishCorrectedPoseIfNew() {
    if (corrected_) {
      if (rings_.empty() || rings_.size() == last_pose_ring_) return;
      last_pose_ring_ = rings_.size();
      publishPose(compose(map_to_odom_, rings_.back().pose), graphPoseCovariance());  // as the last ring was fused
      return;
    }
    const PoseCorrector* c = map_->poseCorrector();
    if (!c || c->rings() == last_pose_ring_) return;
    last_pose_ring_ = c->rings();
    publishPose(c->last().corrected, c->last().covariance);
  }

  void publishPose(const Pose2& pose, const Eigen::Matrix3d& covariance) {
    geometry_msgs::PoseWithCovarianceStamped msg;
    msg.header.frame_id = p_.map_frame;
    msg.header.stamp = ros::Time().fromSec(std::max(0.0, last_ring_time_));
    const geometry_msgs::TransformStamped t = planarTransform(p_.map_frame, p_.odom_frame, pose, msg.header.stamp);
    msg.pose.pose.position.x = t.transform.translation.x;
    msg.pose.pose.position.y = t.transform.translation.y;
    msg.pose.pose.orientation = t.transform.rotation;
    const int index[3] = {0, 1, 5};  // x, y, yaw in ROS's 6 x 6 row-major covariance
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) msg.pose.covariance[index[a] * 6 + index[b]] = covariance(a, b);
    pose_pub_.publish(msg);
    publishMapToOdom();
  }

  // No message may stop the node: anything a callback throws is logged (throttled) and
  // counted, and the node goes on.
  template <typename F>
  void guarded(const char* what, F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      ++callback_errors_;
      ROS_ERROR_THROTTLE(5.0, "mapper_node: %s message refused: %s (%zu so far)", what, e.what(), callback_errors_);
    }
  }

  void onRange(const sensor_msgs::Range::ConstPtr& msg) {
    guarded("Range", [&] {
      waitForTf(msg->header.frame_id, msg->header.stamp);
      offer(converter_->range(*msg, tf_));
      publishLocalMapIfNew();
    });
  }

  // Sonar clouds (rflex, RosAria): points assigned to the config's sonars by mount and axis,
  // a driver's repeats of a sonar's last reading dropped, as `sonar_nn map --bag` does.
  void onCloud(const ros::MessageEvent<const sensor_msgs::PointCloud>& event) {
    guarded("PointCloud", [&] {
      const auto& msg = *event.getConstMessage();
      const std::string topic = event.getConnectionHeader().count("topic") ? event.getConnectionHeader().at("topic") : "cloud";
      const size_t unfit_before = converter_->unfitPoints();
      const size_t base_before = converter_->framesTakenAsBase().size();
      if (msg.header.stamp.isZero()) {  // the rflex B21 driver leaves its clouds unstamped
        sensor_msgs::PointCloud stamped = msg;
        stamped.header.stamp = ros::Time::now();
        waitForTf(stamped.header.frame_id, stamped.header.stamp);
        for (const auto& c : converter_->cloud(topic, stamped, tf_)) offer(c);
      } else {
        waitForTf(msg.header.frame_id, msg.header.stamp);
        for (const auto& c : converter_->cloud(topic, msg, tf_)) offer(c);
      }
      if (converter_->unfitPoints() > unfit_before) {
        ROS_WARN_THROTTLE(5.0, "mapper_node: %zu cloud points on no sonar's axis ignored so far", converter_->unfitPoints());
      }
      if (converter_->framesTakenAsBase().size() > base_before) {
        ROS_WARN("mapper_node: cloud frame '%s' has no transform; its points are taken as in the base frame (RosAria's convention)",
                 converter_->framesTakenAsBase().back().c_str());
      }
      publishLocalMapIfNew();
    });
  }

  void publishLocalMapIfNew() {
    if (!p_.publish_local_map || map_->stats().rings == last_local_ring_) return;
    last_local_ring_ = map_->stats().rings;
    if (auto* local = dynamic_cast<LocalMapInserter*>(&map_->inserter())) {
      nav_msgs::OccupancyGrid g;
      localMapToOccupancyGrid(local->lastLocalMap(), p_.base_frame, g);
      g.header.stamp = ros::Time::now();
      local_pub_.publish(g);
    }
  }

  // The map served: with the pose graph, the one made at its poses.
  const SonarGridMap& shownMap() const { return corrected_ ? *corrected_ : *map_; }

  void fillMap(nav_msgs::OccupancyGrid& g) const {
    toOccupancyGrid(shownMap(), mapFrame(), g);
    g.header.stamp = ros::Time::now();
    g.info.map_load_time = g.header.stamp;
  }

  void publishMap() {
    nav_msgs::OccupancyGrid g;
    fillMap(g);
    map_pub_.publish(g);
    meta_pub_.publish(g.info);
    ROS_INFO_THROTTLE(30.0, "mapper_node: %s", describeStats(map_->stats()).c_str());
  }

  bool onGetMap(nav_msgs::GetMap::Request&, nav_msgs::GetMap::Response& res) {
    fillMap(res.map);
    return true;
  }

  bool onSaveMap(map_msgs::SaveMap::Request& req, map_msgs::SaveMap::Response&) {
    const std::string dir = req.filename.data;
    try {
      makeDirectories(dir);
      writeMapFiles(dir, shownMap());
      ROS_INFO("mapper_node: saved the map to %s/map.{yaml,pgm,png,gridmap.gz}", dir.c_str());
      return true;
    } catch (const std::exception& e) {
      ROS_ERROR("mapper_node: save_map to '%s' failed: %s", dir.c_str(), e.what());
      return false;
    }
  }

  ros::NodeHandle& nh_;
  ros::NodeHandle& pnh_;
  MapperParams p_;
  RobotConfig robot_;
  std::unique_ptr<SonarGridMap> map_;
  std::unique_ptr<SonarMessageConverter> converter_;
  tf2_ros::Buffer tf_;
  TfIntake tf_intake_;
  std::vector<ros::Subscriber> subs_;
  ros::Publisher map_pub_, meta_pub_, local_pub_;
  ros::ServiceServer get_map_srv_, save_map_srv_;
  ros::WallTimer timer_;
  ros::Timer tf_timer_;
  ros::Publisher pose_pub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  size_t last_pose_ring_ = 0;
  double last_ring_time_ = 0.0;
  size_t dropped_no_tf_ = 0;
  size_t callback_errors_ = 0;
  size_t last_local_ring_ = 0;
  ModelSettings settings_;
  // The pose graph (~pose_graph)
  PoseGraphOptions graph_options_;
  std::vector<SonarRing> rings_;          // every ring, at odometry's pose
  std::unique_ptr<SonarGridMap> corrected_;  // the map at the graph's poses (null: no graph)
  Pose2 map_to_odom_;                     // the last run's correction (identity before it)
  size_t graph_rings_ = 0;                // rings the last adopted run placed
  size_t graph_started_at_ = 0;           // rings when the last run began
  std::array<double, 4> graph_noise_ = PoseGraphOptions{}.odometry_noise;  // the odometry noise it used
  std::future<GraphRun> graph_run_;       // last: its worker uses nothing above
};

}  // namespace
}  // namespace sonar_nn::ros_bridge

int main(int argc, char** argv) {
  ros::init(argc, argv, "mapper_node");
  ros::NodeHandle nh, pnh("~");
  try {
    sonar_nn::ros_bridge::MapperNode node(nh, pnh);
    if (node.replayMode()) node.replay();
    ros::spin();
    node.logFinalStats();
  } catch (const std::exception& e) {
    ROS_FATAL("mapper_node: %s", e.what());
    return 2;
  }
  return 0;
}
