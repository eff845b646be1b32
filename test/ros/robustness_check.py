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


def start_mapper(prefix, *params):
    """A mapper_node of its own, PREFIX_mapper, publishing PREFIX_map (and its metadata and service)."""
    return subprocess.Popen([helpers.executable("mapper_node"), "__name:=%s_mapper" % prefix] + list(params) +
                            ["_map_update_interval:=0.5", "map:=%s_map" % prefix, "map_metadata:=%s_map_metadata" % prefix,
                             "dynamic_map:=%s_dynamic_map" % prefix])


def map_value(m, x, y):
    """An OccupancyGrid's value (0-100, -1 unknown) at the world point (x, y)."""
    ix = int((x - m.info.origin.position.x) / m.info.resolution)
    iy = int((y - m.info.origin.position.y) / m.info.resolution)
    return m.data[iy * m.info.width + ix]


def node_pid(name):
    uri = rosgraph.Master("/robustness_check").lookupNode(name)
    _, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/robustness_check")
    return pid


class Robustness(unittest.TestCase):
    def test_burst_without_tf_and_rep117(self):
        if not rospy.core.is_initialized():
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
            # Now and then a frame id with a number far too long for any integer type.
            r.header.frame_id = "sonar_%d" % (i % 24) if i % 997 else "sonar_" + "9" * 40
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

    def test_rflex_point_cloud_input(self):
        """The B21 rflex driver's PointCloud: three sonars see a wall 1 m ahead, the rest are absent."""
        import tf2_ros
        from geometry_msgs.msg import Point32, TransformStamped
        from nav_msgs.msg import OccupancyGrid
        from sensor_msgs.msg import PointCloud
        if not rospy.core.is_initialized():
            rospy.init_node("robustness_check")
        node = start_mapper("rflex", "_sonar_cloud_topics:=[sonar_cloud_body]", "_range_topics:=[]", "_base_frame:=base")
        try:
            broadcaster = tf2_ros.StaticTransformBroadcaster()
            t = TransformStamped()
            t.header.stamp = rospy.Time.now()
            t.header.frame_id = "odom"
            t.child_frame_id = "body"
            t.transform.rotation.w = 1.0
            broadcaster.sendTransform(t)
            maps = []
            rospy.Subscriber("/rflex_map", OccupancyGrid, lambda m: maps.append(m))
            pub = rospy.Publisher("/sonar_cloud_body", PointCloud, queue_size=100)
            helpers.wait_for(lambda: pub.get_num_connections() > 0 and maps, 30, "the rflex mapper")
            for k in range(60):
                cloud = PointCloud()
                cloud.header.stamp = rospy.Time.now()
                cloud.header.frame_id = "body"
                for i in (23, 0, 1):  # -15, 0, +15 degrees: the wall x = 1.26 m (1.0 m from the ring)
                    a = math.radians(15.0 * (i if i < 12 else i - 24))
                    r = 1.26 / math.cos(a)
                    cloud.points.append(Point32(x=r * math.cos(a), y=r * math.sin(a), z=0.0))
                pub.publish(cloud)
                time.sleep(0.05)
            time.sleep(2.0)
            m = maps[-1]
            wall, half_way = map_value(m, 1.28, 0.0), map_value(m, 0.7, 0.0)
            print("[ figures  ] rflex cloud: map value at the wall %d, half way %d (0-100, -1 unknown)" % (wall, half_way))
            self.assertGreaterEqual(wall, 65)
            self.assertTrue(0 <= half_way <= 35)
        finally:
            node.terminate()
            node.wait(10)

    def test_corrupt_transforms_do_not_stop_the_mapping(self):
        """TF stamped at the end of ros::Time, with NaN, and an hour back, between two places the
        robot maps: the node stays up and maps the second place too."""
        import tf2_ros
        from geometry_msgs.msg import TransformStamped
        from nav_msgs.msg import OccupancyGrid
        if not rospy.core.is_initialized():
            rospy.init_node("robustness_check")
        node = start_mapper("tf", "_range_topics:=[tf_sonar]", "_odom_frame:=odom_t", "_base_frame:=base_t")
        try:
            broadcaster = tf2_ros.TransformBroadcaster()
            maps = []
            rospy.Subscriber("/tf_map", OccupancyGrid, lambda m: maps.append(m))
            pub = rospy.Publisher("/tf_sonar", Range, queue_size=1000)
            helpers.wait_for(lambda: pub.get_num_connections() > 0 and maps, 30, "the TF test's mapper")

            def transform(stamp, x):
                t = TransformStamped()
                t.header.stamp = stamp
                t.header.frame_id = "odom_t"
                t.child_frame_id = "base_t"
                t.transform.translation.x = x
                t.transform.rotation.w = 1.0
                return t

            def rings_at(x, n):  # a wall all round, 1 m from every transducer
                for _ in range(n):
                    stamp = rospy.Time.now()
                    broadcaster.sendTransform(transform(stamp, x))
                    time.sleep(0.05)
                    for i in range(24):
                        r = Range()
                        r.header.stamp = stamp
                        r.header.frame_id = "sonar_%d" % i
                        r.radiation_type = Range.ULTRASOUND
                        r.min_range, r.max_range = 0.15, 6.0
                        r.range = 1.0
                        pub.publish(r)
                    time.sleep(0.2)

            rings_at(0.0, 6)
            end_of_time = transform(rospy.Time.now(), 0.0)
            end_of_time.header.stamp.secs = 4294967000
            not_a_number = transform(rospy.Time.now(), float("nan"))
            hour_back = transform(rospy.Time.now() - rospy.Duration(3600.0), 50.0)
            for t in (end_of_time, not_a_number, hour_back):
                broadcaster.sendTransform(t)
            time.sleep(0.5)
            rings_at(4.0, 6)
            time.sleep(1.5)
            self.assertIsNone(node.poll(), "the mapper died")
            wall, inside = map_value(maps[-1], 5.26, 0.0), map_value(maps[-1], 4.6, 0.0)
            print("[ figures  ] after corrupt TF: map value at the second place's wall %d, inside it %d (0-100, -1 unknown)"
                  % (wall, inside))
            self.assertGreaterEqual(wall, 65)
            self.assertTrue(0 <= inside <= 35)
        finally:
            node.terminate()
            node.wait(10)

    def test_bad_startup_files_are_fatal_errors(self):
        bad = helpers.scratch("bad")
        with open(bad + "/robot.yaml", "w") as f:
            f.write("name: r\nrobot_radius: -1\n")
        for k, (args, fragment) in enumerate([(["_robot_config:=" + bad + "/robot.yaml"], "robot_radius: must be > 0"),
                               (["_nn_model:=" + bad + "/missing.yaml"], "no such file"),
                               (["_model:=oracle"], "needs the true plant, which a live robot does not have")]):
            done = subprocess.run([helpers.executable("mapper_node"), "__name:=bad_mapper_%d" % k] + args,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
            self.assertEqual(done.returncode, 2, done.stdout)
            self.assertIn(fragment, done.stdout)


if __name__ == "__main__":
    rostest.rosrun("sonar_nn_mapping", "robustness", Robustness)
