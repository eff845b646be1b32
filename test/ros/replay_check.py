#!/usr/bin/python3
"""rostest: mapper_node in replay mode maps a simulated rawlog and serves it."""
import os
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap
from map_msgs.srv import SaveMap
from std_msgs.msg import String

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import helpers  # noqa: E402


class Replay(unittest.TestCase):
    def test_replayed_rawlog_is_mapped_and_served(self):
        rospy.init_node("replay_check")
        work = helpers.scratch("replay")
        helpers.sonar_nn("plant", "--preset", "corridor2", "--out", work + "/plant")
        helpers.sonar_nn("simulate", "--plant", work + "/plant/plant.yaml", "--out", work + "/run")
        ranges = []
        rospy.Subscriber("/sonar", rospy.AnyMsg, lambda m: ranges.append(1))
        node = subprocess.Popen([helpers.executable("mapper_node"), "_rawlog_file:=" + work + "/run/run.rawlog",
                                 "_rate:=10", "__name:=replay_mapper"])  # paced, so this test hears the Range messages
        try:
            rospy.wait_for_service("/dynamic_map", 30)
            maps = []
            rospy.Subscriber("/map", OccupancyGrid, lambda m: maps.append(m))
            helpers.wait_for(lambda: maps and sum(1 for v in maps[-1].data if v >= 65) > 200, 60, "the replayed map")
            # The replay is paced at 10x: wait for the log's duration before saving the map.
            with open(work + "/run/truth_path.txt") as f:
                last_t = [float(l.split()[0]) for l in f if l.strip() and not l.startswith("#")][-1]
            time.sleep(last_t / 10.0 + 3.0)
            got = rospy.ServiceProxy("/dynamic_map", GetMap)()
            self.assertGreater(got.map.info.width, 0)
            rospy.wait_for_service("/replay_mapper/save_map", 10)
            rospy.ServiceProxy("/replay_mapper/save_map", SaveMap)(String(data=work + "/map"))
            s = helpers.score(work + "/map", work + "/plant", work + "/run/truth_path.txt")
            print("[ figures  ] replay corridor2: %s" % s)
            self.assertGreater(s["wall_recall"], 0.7)
            self.assertGreater(s["balanced_accuracy"], 0.8)
            self.assertGreater(len(ranges), 100, "replay publishes the Range messages")
        finally:
            node.terminate()
            node.wait(10)


if __name__ == "__main__":
    rostest.rosrun("sonar_nn_mapping", "replay", Replay)
