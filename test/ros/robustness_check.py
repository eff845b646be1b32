#!/usr/bin/python3
"""rostest: mapper_node survives missing TF, REP 117 specials and a burst of 10,000 Range
messages with bounded memory; bad start-up files give a clear fatal error."""
import math
import os
import subprocess
import sys
import time
import unittest

import xmlrpc.client

import rosgraph
import rospy
import rostest
from nav_msgs.srv import GetMap
from sensor_msgs.msg import Range

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import helpers  # noqa: E402


def rss_kib(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def node_pid(name):
    uri = rosgraph.Master("/robustness_check").lookupNode(name)
    _, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/robustness_check")
    return pid


class Robustness(unittest.TestCase):
    def test_burst_without_tf_and_rep117(self):
        rospy.init_node("robustness_check")
        rospy.wait_for_service("/dynamic_map", 30)
        pid = node_pid("/mapper_node")
        pub = rospy.Publisher("/sonar", Range, queue_size=1000)
        time.sleep(1.0)
        before = rss_kib(pid)
        specials = [float("nan"), float("inf"), float("-inf"), -1.0, 1.5]
        for i in range(10000):
            r = Range()
            r.header.stamp = rospy.Time.now()
            r.header.frame_id = "sonar_%d" % (i % 24)
            r.radiation_type = Range.ULTRASOUND
            r.min_range, r.max_range = 0.15, 6.0
            r.range = specials[i % len(specials)]
            pub.publish(r)
            if i % 500 == 0:
                time.sleep(0.01)
        time.sleep(3.0)
        after = rss_kib(pid)
        print("[ figures  ] mapper_node VmRSS before the burst %d KiB, after 10,000 Range messages %d KiB (+%d KiB)"
              % (before, after, after - before))
        self.assertLess(after - before, 30 * 1024)  # stated bound: under 30 MiB growth
        got = rospy.ServiceProxy("/dynamic_map", GetMap)()  # still answering
        self.assertGreater(got.map.info.width, 0)

    def test_bad_startup_files_are_fatal_errors(self):
        bad = helpers.scratch("bad")
        with open(bad + "/robot.yaml", "w") as f:
            f.write("name: r\nrobot_radius: -1\n")
        for k, (args, fragment) in enumerate([(["_robot_config:=" + bad + "/robot.yaml"], "robot_radius: must be > 0"),
                               (["_nn_model:=" + bad + "/missing.yaml"], "no such file"),
                               (["_model:=oracle"], "oracle needs ground truth")]):
            done = subprocess.run([helpers.executable("mapper_node"), "__name:=bad_mapper_%d" % k] + args,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
            self.assertEqual(done.returncode, 2, done.stdout)
            self.assertIn(fragment, done.stdout)


if __name__ == "__main__":
    rostest.rosrun("sonar_nn_mapping", "robustness", Robustness)
