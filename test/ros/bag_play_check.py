#!/usr/bin/python3
"""rostest: `rosbag play` of a simulated robot's bag, in each driver's convention, into
mapper_node gives the map `sonar_nn map --bag` makes offline (scores within 0.02)."""
import os
import subprocess
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import helpers  # noqa: E402

# Per driver: the mapper's parameters for the bag's topics and frames (as the launch files set them).
DRIVERS = {
    "range": ["_driver:=range", "_range_topics:=[sonar]", "_sonar_cloud_topics:=[]"],
    "rflex": ["_driver:=rflex", "_range_topics:=[]", "_sonar_cloud_topics:=[sonar_cloud_body]"],
    "rosaria": ["_driver:=rosaria", "_range_topics:=[]", "_sonar_cloud_topics:=[/RosAria/sonar]", "_base_frame:=base_link"],
}
RATE = 5.0


class BagPlay(unittest.TestCase):
    def test_played_bags_map_as_offline(self):
        rospy.init_node("bag_play_check")
        work = helpers.scratch("bagplay")
        helpers.sonar_nn("plant", "--preset", "plant2", "--out", work + "/plant")
        for driver, params in DRIVERS.items():
            sim = "%s/sim_%s" % (work, driver)
            bag = sim + ".bag"
            helpers.sonar_nn("simulate", "--plant", work + "/plant/plant.yaml", "--out", sim, "--bag", bag, "--driver", driver)
            helpers.sonar_nn("map", "--bag", bag, "--out", sim + "/offline")
            offline = helpers.score(sim + "/offline", work + "/plant", sim + "/truth_path.txt")
            name = "bag_mapper_" + driver
            node = subprocess.Popen([helpers.executable("mapper_node"), "__name:=" + name] + params)
            try:
                helpers.play_bag_and_save(bag, name, sim + "/played", RATE)
                played = helpers.score(sim + "/played", work + "/plant", sim + "/truth_path.txt")
            finally:
                node.terminate()
                node.wait(10)
            print("[ figures  ] %s bag: offline balanced accuracy %.4f wall recall %.3f; rosbag play %.4f / %.3f"
                  % (driver, offline["balanced_accuracy"], offline["wall_recall"], played["balanced_accuracy"], played["wall_recall"]))
            self.assertAlmostEqual(played["balanced_accuracy"], offline["balanced_accuracy"], delta=0.02, msg=driver)
            self.assertAlmostEqual(played["wall_recall"], offline["wall_recall"], delta=0.02, msg=driver)
            self.assertAlmostEqual(played["false_free_rate"], offline["false_free_rate"], delta=0.02, msg=driver)


if __name__ == "__main__":
    rostest.rosrun("sonar_nn_mapping", "bag_play", BagPlay)
