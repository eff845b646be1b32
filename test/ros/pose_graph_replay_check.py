#!/usr/bin/python3
"""rostest: mapper_node with ~correct_odometry and ~pose_graph, replaying a drifting rawlog,
serves the map `sonar_nn map --correct-poses --pose-graph` makes of it, and publishes the
map -> odom transform that takes the last odometry pose to that command's last corrected pose."""
import math
import os
import subprocess
import sys
import unittest

import rospy
import rostest
import tf2_ros
from map_msgs.srv import SaveMap
from rosgraph_msgs.msg import Log
from std_msgs.msg import String

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import helpers  # noqa: E402


def last_pose(trajectory):
    with open(trajectory) as f:
        rows = [l.split() for l in f if l.strip() and not l.startswith("#")]
    return tuple(float(v) for v in rows[-1][1:4])


class PoseGraphReplay(unittest.TestCase):
    def test_replay_with_the_pose_graph_maps_as_the_command_line_does(self):
        rospy.init_node("pose_graph_replay_check")
        buf = tf2_ros.Buffer(rospy.Duration(30.0))
        tf2_ros.TransformListener(buf)
        work = helpers.scratch("pose_graph")
        # A validation plant (random seeds below 1000), odometry drifting on all four parameters.
        helpers.sonar_nn("plant", "--random", "501", "--surface", "rough", "--out", work + "/plant")
        helpers.sonar_nn("simulate", "--plant", work + "/plant/plant.yaml", "--seed", "1", "--odometry-noise",
                         "0.03,0.03,0.03,0.03", "--out", work + "/run")
        rawlog, truth = work + "/run/run.rawlog", work + "/run/truth_path.txt"
        helpers.sonar_nn("map", "--rawlog", rawlog, "--out", work + "/raw")
        helpers.sonar_nn("map", "--rawlog", rawlog, "--correct-poses", "--pose-graph", "--out", work + "/graph")
        raw = helpers.score(work + "/raw", work + "/plant", truth)
        cli = helpers.score(work + "/graph", work + "/plant", truth)
        node = subprocess.Popen([helpers.executable("mapper_node"), "_rawlog_file:=" + rawlog, "_correct_odometry:=true",
                                 "_pose_graph:=true", "_publish_replay:=false", "__name:=graph_mapper"])
        lines = []  # the node's log messages
        rospy.Subscriber("/rosout", Log, lambda m: lines.append(m.msg) if m.name.endswith("graph_mapper") else None)
        try:
            # The replay serves callbacks as it plays: the map is saved once it says it is done
            # (after the graph's last run over the whole log).
            helpers.wait_for(lambda: any("replay done" in l for l in lines), 120, "the node's replay to end")
            rospy.wait_for_service("/graph_mapper/save_map", 30)
            rospy.ServiceProxy("/graph_mapper/save_map", SaveMap)(String(data=work + "/node"))
            served = helpers.score(work + "/node", work + "/plant", truth)
            map_odom = buf.lookup_transform("map", "odom", rospy.Time(0), rospy.Duration(10.0))
        finally:
            node.terminate()
            node.wait(10)
        runs = [l for l in lines if "pose graph over" in l]
        print("[ figures  ] %d runs of the graph; the last: %s" % (len(runs), runs[-1].strip() if runs else "none"))
        t = map_odom.transform
        correction = (t.translation.x, t.translation.y, helpers.yaw(t.rotation))
        implied = helpers.compose(correction, last_pose(work + "/raw/trajectory.txt"))
        corrected = last_pose(work + "/graph/trajectory.txt")
        gap = math.hypot(implied[0] - corrected[0], implied[1] - corrected[1])
        turn = abs(math.atan2(math.sin(implied[2] - corrected[2]), math.cos(implied[2] - corrected[2])))
        print("[ figures  ] balanced accuracy: odometry %.4f, map --pose-graph %.4f, the node's %.4f; map -> odom "
              "(%.3f m, %.3f m, %.2f deg); its last pose %.4f m and %.3f deg from the command line's" %
              (raw["balanced_accuracy"], cli["balanced_accuracy"], served["balanced_accuracy"], t.translation.x,
               t.translation.y, math.degrees(helpers.yaw(t.rotation)), gap, math.degrees(turn)))
        # The node's last run places every ring as the command line does (its map is larger,
        # centred on the odometry origin).
        self.assertLess(abs(served["balanced_accuracy"] - cli["balanced_accuracy"]), 0.005)
        self.assertLess(gap, 0.005)
        self.assertLess(turn, math.radians(0.1))
        # And the correction is worth having on this drifting run.
        self.assertGreater(served["balanced_accuracy"], raw["balanced_accuracy"] + 0.05)


if __name__ == "__main__":
    rostest.rosrun("sonar_nn_mapping", "pose_graph_replay", PoseGraphReplay)
