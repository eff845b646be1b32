"""Shared helpers for the rostests: running sonar_nn, scoring a saved map, planar poses."""
import json
import math
import os
import subprocess
import tempfile
import time

import rospy

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def executable(name):
    """Path of one of the package's programs: the install space's, else the build space's. Under
    the sanitized suite (the sanitized build's libraries on the library path) the sanitized
    build's: a regular program would load the sanitized libraries without their runtime, and
    crash."""
    dirs = ["install/sonar_nn_mapping/lib", "build/sonar_nn_mapping/devel/lib"]
    path = os.environ.get("LD_LIBRARY_PATH", "")
    if "install-asan" in path or "build-asan" in path:
        dirs = ["install-asan/sonar_nn_mapping/lib", "build-asan/sonar_nn_mapping/devel/lib"]
    for candidate in [os.path.join(ROOT, d, "sonar_nn_mapping", name) for d in dirs]:
        if os.access(candidate, os.X_OK):
            return candidate
    raise RuntimeError("%s is not built (looked in install/ and build/ under %s)" % (name, ROOT))


def sonar_nn(*args):
    """Runs the package's sonar_nn command line and returns its stdout."""
    done = subprocess.run([executable("sonar_nn")] + list(args),
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError("sonar_nn %s failed (%d): %s" % (" ".join(args), done.returncode, done.stderr))
    return done.stdout


def score(map_dir, truth_dir, trajectory):
    """The project's scorer on a saved map: the eval JSON as a dict."""
    return json.loads(sonar_nn("eval", "--map", map_dir + "/map.yaml", "--truth", truth_dir + "/truth.yaml",
                               "--trajectory", trajectory))


def wait_for(predicate, timeout_s, what):
    deadline = time.time() + timeout_s
    while time.time() < deadline and not rospy.is_shutdown():
        if predicate():
            return
        time.sleep(0.2)
    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout_s, what))


def scratch(name):
    return tempfile.mkdtemp(prefix="sonar_nn_rostest_%s_" % name)


def play_bag_and_save(bag, node, out_dir, rate=5.0):
    """Plays `bag` on its clock into a running mapper node named `node` and saves its map to
    `out_dir`: the node's save_map must be up; the last messages get two seconds to arrive."""
    from map_msgs.srv import SaveMap
    from std_msgs.msg import String
    rospy.wait_for_service("/%s/save_map" % node, 60)
    time.sleep(1.0)  # the node's subscriptions and TF listener connect
    subprocess.run(["rosbag", "play", "--clock", "-q", "-r", str(rate), bag], check=True, timeout=120)
    time.sleep(2.0)
    rospy.ServiceProxy("/%s/save_map" % node, SaveMap)(String(data=out_dir))


def yaw(q):
    """The heading of a geometry_msgs quaternion (rad)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def compose(a, b):
    """Planar poses (x, y, phi): b in a's frame, in a's parent's."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])
