"""Shared helpers for the rostests: running sonar_nn, scoring a saved map."""
import json
import os
import subprocess
import tempfile
import time

import rospy

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def executable(name):
    """Path of one of the package's programs: the install space's, else the build space's."""
    for candidate in [os.path.join(ROOT, "install", "sonar_nn_mapping", "lib", "sonar_nn_mapping", name),
                      os.path.join(ROOT, "build", "sonar_nn_mapping", "devel", "lib", "sonar_nn_mapping", name)]:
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
