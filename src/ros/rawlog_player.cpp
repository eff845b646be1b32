#include "rawlog_player.h"

#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRange.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Range.h>
#include <tf2_ros/transform_broadcaster.h>

#include "msg_conversion.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/mapping/replay.h"

namespace sonar_nn::ros_bridge {

RawlogPlayer::RawlogPlayer(ros::NodeHandle& nh, Options options) : nh_(nh), o_(std::move(options)) {}

std::string RawlogPlayer::play(const std::string& path, SonarGridMap& map) {
  ros::Publisher range_pub = nh_.advertise<sensor_msgs::Range>("sonar", 100);
  ros::Publisher clock_pub;
  if (o_.publish_clock) clock_pub = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  tf2_ros::TransformBroadcaster broadcaster;
  ObservationReplayer replayer(map);
  double first_t = -1.0;
  const ros::WallTime wall_start = ros::WallTime::now();
  try {
    forEachRawlogObservation(path, [&](const mrpt::obs::CObservation::Ptr& o) {
      if (!ros::ok()) return;
      const double t = mrpt::Clock::toDouble(o->timestamp);
      if (first_t < 0) first_t = t;
      if (o_.rate > 0) {
        const ros::WallTime due = wall_start + ros::WallDuration((t - first_t) / o_.rate);
        const ros::WallDuration wait = due - ros::WallTime::now();
        if (wait.toSec() > 0) wait.sleep();
      }
      const ros::Time stamp = ros::Time(t);
      if (o_.publish_clock) {
        rosgraph_msgs::Clock c;
        c.clock = stamp;
        clock_pub.publish(c);
      }
      replayer.feed(*o);  // the same replay as `sonar_nn map`
      if (o_.publish_messages) {
        if (const auto* odo = dynamic_cast<const mrpt::obs::CObservationOdometry*>(o.get())) {
          broadcaster.sendTransform(odomTransform(odo->odometry, stamp, o_.odom_frame, o_.base_frame));
        } else if (const auto* range = dynamic_cast<const mrpt::obs::CObservationRange*>(o.get())) {
          for (const auto& m : range->sensedData) range_pub.publish(rangeMessage(*range, m, stamp));
        }
      }
      ros::spinOnce();
    });
  } catch (const DamagedRawlogError& e) {
    return e.what();
  }
  return "";
}

}  // namespace sonar_nn::ros_bridge
