#!/usr/bin/python3
"""rostest: p3dx_mapping.launch, fed by `rosbag play --clock` of a simulated RosAria bag (P3-DX
front array), maps as `sonar_nn map --bag` does offline."""
import os
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import helpers  # noqa: E402


class P3dxLaunch(unittest.TestCase):
    def test_rosaria_bag_through_the_launch_file(self):
        rospy.init_node("p3dx_launch_check")
        work = helpers.scratch("p3dx_launch")
        helpers.sonar_nn("plant", "--preset", "plant2", "--out", work + "/plant")
        helpers.sonar_nn("simulate", "--plant", work + "/plant/plant.yaml", "--robot", "p3dx_front.yaml", "--out", work + "/run",
                         "--bag", work + "/run.bag", "--driver", "rosaria")
        helpers.sonar_nn("map", "--bag", work + "/run.bag", "--robot", "p3dx_front.yaml", "--out", work + "/offline")
        offline = helpers.score(work + "/offline", work + "/plant", work + "/run/truth_path.txt")
        helpers.play_bag_and_save(work + "/run.bag", "mapper_node", work + "/launched")
        launched = helpers.score(work + "/launched", work + "/plant", work + "/run/truth_path.txt")
        print("[ figures  ] p3dx_mapping.launch: balanced accuracy %.4f (offline %.4f), wall recall %.3f (%.3f), false-free %.3f (%.3f)"
              % (launched["balanced_accuracy"], offline["balanced_accuracy"], launched["wall_recall"], offline["wall_recall"],
                 launched["false_free_rate"], offline["false_free_rate"]))
        self.assertGreater(launched["balanced_accuracy"], 0.8)
        self.assertAlmostEqual(launched["balanced_accuracy"], offline["balanced_accuracy"], delta=0.02)
        self.assertAlmostEqual(launched["false_free_rate"], offline["false_free_rate"], delta=0.02)


if __name__ == "__main__":
    rostest.rosrun("sonar_nn_mapping", "p3dx_launch", P3dxLaunch)
