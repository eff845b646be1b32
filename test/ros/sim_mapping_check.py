#!/usr/bin/python3
"""rostest: sim_node + mapper_node on the smooth plant2; the map must show the plant's walls."""
import os
import sys
import time
import unittest

import rospy
import rostest
from map_msgs.srv import SaveMap
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap
from std_msgs.msg import String

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import helpers  # noqa: E402


class SimMapping(unittest.TestCase):
    def test_walls_appear_where_the_plant_has_them(self):
        rospy.init_node("sim_mapping_check")
        truth_path = rospy.get_param("~truth_path_file")
        duration = rospy.get_param("~wait_s", 30.0)
        maps = []
        rospy.Subscriber("/map", OccupancyGrid, lambda m: maps.append(m))
        helpers.wait_for(lambda: maps and any(v >= 0 for v in maps[-1].data), 60, "a /map with observed cells")
        helpers.wait_for(lambda: os.path.exists(truth_path), 30, "the true path file")
        time.sleep(duration)  # let the simulated robot finish its trajectory
        rospy.wait_for_service("/dynamic_map", 10)
        got = rospy.ServiceProxy("/dynamic_map", GetMap)()
        self.assertGreater(got.map.info.width, 0)
        self.assertGreater(sum(1 for v in got.map.data if v >= 65), 200)  # occupied cells exist
        out = helpers.scratch("sim")
        rospy.wait_for_service("/mapper_node/save_map", 10)
        rospy.ServiceProxy("/mapper_node/save_map", SaveMap)(String(data=out + "/map"))
        truth = helpers.scratch("truth")
        helpers.sonar_nn("plant", "--preset", "plant2", "--out", truth)
        s = helpers.score(out + "/map", truth, truth_path)
        print("[ figures  ] live sim plant2: %s" % s)
        # Stated bar: walls are where the plant has them, and little free space through them.
        self.assertGreater(s["wall_recall"], 0.7)
        self.assertGreater(s["balanced_accuracy"], 0.8)
        self.assertLess(s["false_free_rate"], 0.2)


if __name__ == "__main__":
    rostest.rosrun("sonar_nn_mapping", "sim_mapping", SimMapping)
