#!/usr/bin/python3
"""rostest: mapper_node with ~correct_odometry publishes /map in frame map, its corrected pose,
and a map -> odom transform that, composed with odometry, gives that pose (REP 105). With
--graph (the node run with ~pose_graph) the transform also changes as the graph runs."""
import math
import os
import sys
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import helpers  # noqa: E402

GRAPH = "--graph" in sys.argv
if GRAPH:
    sys.argv.remove("--graph")


def planar(t):
    return (t.transform.translation.x, t.transform.translation.y, helpers.yaw(t.transform.rotation))


class PoseCorrectionNode(unittest.TestCase):
    def test_map_to_odom_is_consistent_with_the_corrected_pose(self):
        rospy.init_node("pose_correction_check")
        buf = tf2_ros.Buffer(rospy.Duration(30.0))
        tf2_ros.TransformListener(buf)
        maps = []
        checks = []  # (position error m, heading error rad, |map -> odom| m)
        corrections = set()  # the map -> odom transforms seen, to the millimetre

        def on_pose(msg):
            try:
                odom_base = buf.lookup_transform("odom", "base_link", msg.header.stamp, rospy.Duration(0.2))
                map_odom = buf.lookup_transform("map", "odom", rospy.Time(0))
            except (tf2_ros.LookupException, tf2_ros.ExtrapolationException, tf2_ros.ConnectivityException):
                return
            implied = helpers.compose(planar(map_odom), planar(odom_base))
            corrections.add(tuple(round(v, 3) for v in planar(map_odom)))
            p = msg.pose.pose
            d = math.hypot(implied[0] - p.position.x, implied[1] - p.position.y)
            turn = implied[2] - helpers.yaw(p.orientation)
            h = abs(math.atan2(math.sin(turn), math.cos(turn)))
            checks.append((d, h, math.hypot(*planar(map_odom)[:2]), msg.header.frame_id, msg.pose.covariance[0]))

        rospy.Subscriber("/mapper_node/pose", PoseWithCovarianceStamped, on_pose)
        rospy.Subscriber("/map", OccupancyGrid, lambda m: maps.append(m))
        wanted = 300 if GRAPH else 150  # with the graph, several of its runs (one every 45 rings)
        helpers.wait_for(lambda: len(checks) >= wanted, 90, "%d corrected poses with their transforms" % wanted)
        helpers.wait_for(lambda: maps, 10, "a /map")
        worst_d = sorted(c[0] for c in checks)[int(0.95 * len(checks))]
        worst_h = sorted(c[1] for c in checks)[int(0.95 * len(checks))]
        moved = max(c[2] for c in checks)
        print("[ figures  ] %d poses: 95th percentile |pose - map->odom (+) odom->base| %.4f m, %.3f deg; "
              "largest map->odom offset %.3f m; %d distinct map->odom" % (len(checks), worst_d, math.degrees(worst_h), moved,
                                                                          len(corrections)))
        self.assertEqual(maps[-1].header.frame_id, "map")
        self.assertTrue(all(c[3] == "map" for c in checks))
        self.assertTrue(all(c[4] > 0.0 for c in checks))  # a covariance is given
        # The transform composed with odometry is the corrected pose (a newer ring may have
        # moved it by a few millimetres meanwhile).
        self.assertLess(worst_d, 0.02)
        self.assertLess(worst_h, math.radians(1.0))
        # With drifting odometry the correction is not the identity.
        self.assertGreater(moved, 0.005)
        if GRAPH:
            # The graph runs every 45 rings (about 3 s here): map -> odom changes at each run, and
            # stands between runs.
            self.assertGreaterEqual(len(corrections), 3)
            self.assertLess(len(corrections), len(checks) / 4)


if __name__ == "__main__":
    rostest.rosrun("sonar_nn_mapping", "pose_correction", PoseCorrectionNode)
