#!/usr/bin/python3
"""Node soak: mapper_node fed by sim_node (plant2, looping, accelerated) for hours of robot time,
once clean and once with bursts of malformed messages; prints resident memory over the run,
the messages sent, the node's own counts and the final map's score. Run by scripts/soak.sh."""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import helpers  # noqa: E402


def rss_kib(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def soak(robot_hours, rate, bad, env, work):
    """One run on the master of `env` (this process's rospy node stays on it between runs)."""
    procs = []
    log = open(os.path.join(work, "mapper_%s.log" % ("bad" if bad else "clean")), "w")
    try:
        truth_path = os.path.join(work, "truth_path.txt")
        procs.append(subprocess.Popen([helpers.executable("sim_node"), "_plant:=plant2", "_rate:=%g" % rate, "_loop:=true",
                                       "_truth_path_file:=" + truth_path], env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        mapper = subprocess.Popen([helpers.executable("mapper_node"), "_map_update_interval:=5.0", "_queue_size:=2000"],
                                  env=env, stdout=log, stderr=subprocess.STDOUT)
        procs.append(mapper)
        import rospy
        import tf2_ros
        from geometry_msgs.msg import TransformStamped
        from map_msgs.srv import SaveMap
        from sensor_msgs.msg import Range
        from std_msgs.msg import String
        if not rospy.core.is_initialized():
            rospy.init_node("soak", anonymous=True, disable_signals=True)
        rospy.wait_for_service("/mapper_node/save_map", 60)
        pub = rospy.Publisher("/sonar", Range, queue_size=2000)
        tf_pub = tf2_ros.TransformBroadcaster()
        deadline = time.time() + 10.0
        while pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        wall_s = robot_hours * 3600.0 / rate
        start = time.time()
        samples = []  # (wall s, RSS KiB)
        sent_bad = {"range": 0, "tf": 0}
        specials = [float("nan"), float("inf"), float("-inf"), -1.0, -1e30, 1e30]
        frames = ["sonar_%d" % 99, "sonar_" + "9" * 40, "", "x" * 5000, "sonar_-3", "base_link", "sonar_3 "]
        next_burst = start + 5.0
        while time.time() - start < wall_s:
            now = time.time()
            if not samples or now - samples[-1][0] - start >= 10.0:
                samples.append((now - start, rss_kib(mapper.pid)))
            if bad and now >= next_burst:
                next_burst = now + 5.0
                for i in range(300):
                    r = Range()
                    r.header.stamp = rospy.Time.now()
                    r.header.frame_id = frames[i % len(frames)] if i % 3 else "sonar_%d" % (i % 24)
                    r.radiation_type = Range.ULTRASOUND
                    r.min_range, r.max_range = 0.15, 6.0
                    r.range = specials[i % len(specials)]
                    pub.publish(r)
                    sent_bad["range"] += 1
                for i in range(20):  # TF with NaN, stamped at the end of ros::Time, an hour back (a bag looping)
                    t = TransformStamped()
                    t.header.frame_id = "odom"
                    t.child_frame_id = "base_link"
                    if i % 4 == 1:
                        t.header.stamp = rospy.Time.now()
                        t.transform.translation.x = float("nan")
                        t.transform.rotation.w = 1.0
                    elif i % 4 == 3:
                        t.header.stamp = rospy.Time(4294967000, 0)
                        t.transform.translation.x = 50.0
                        t.transform.rotation.w = 1.0
                    else:
                        t.header.stamp = rospy.Time.now() - rospy.Duration(3600.0)
                        t.transform.translation.x = 50.0
                        t.transform.rotation.w = 1.0
                    tf_pub.sendTransform(t)
                    sent_bad["tf"] += 1
            time.sleep(0.2)
        alive = mapper.poll() is None
        samples.append((time.time() - start, rss_kib(mapper.pid)))
        out = os.path.join(work, "map_%s" % ("bad" if bad else "clean"))
        saved = False
        if alive:
            rospy.ServiceProxy("/mapper_node/save_map", SaveMap)(String(data=out))
            saved = True
        time.sleep(1.0)
        mapper.send_signal(2)
        mapper.wait(20)
        log.close()
        text = open(log.name).read()
        text = re.sub(r"\x1b\[[0-9;]*m", "", text)
        stats = re.findall(r"mapper_node: at shutdown: (.*)", text) or re.findall(r"mapper_node: (\d+ readings used.*)", text)
        truth = os.path.join(work, "truth")
        if not os.path.exists(truth + "/truth.yaml"):
            helpers.sonar_nn("plant", "--preset", "plant2", "--out", truth)
        score = helpers.score(out, truth, truth_path) if saved else {}
        warm = [kib for s, kib in samples if s >= 0.1 * wall_s]
        return {"bad": bad, "robot_hours": robot_hours, "rate": rate, "wall_s": wall_s, "alive": alive,
                "rss_warm_kib": warm[0] if warm else 0, "rss_end_kib": samples[-1][1], "rss_max_kib": max(k for _, k in samples),
                "sent_bad": sent_bad, "node_stats": stats[-1] if stats else "", "score": score,
                "warnings": len(re.findall(r"WARN|ERROR", text))}
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()


def main():
    hours = float(sys.argv[1]) if len(sys.argv) > 1 else 3.0
    rate = float(sys.argv[2]) if len(sys.argv) > 2 else 40.0
    work = sys.argv[3] if len(sys.argv) > 3 else tempfile.mkdtemp(prefix="sonar_nn_soak_")
    os.makedirs(work, exist_ok=True)
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:11411")
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    core = subprocess.Popen(["roscore", "-p", "11411"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(4.0)
        results = [soak(hours, rate, False, env, work), soak(hours, rate, True, env, work)]
    finally:
        core.terminate()
        core.wait(20)
    json.dump(results, open(os.path.join(work, "soak.json"), "w"), indent=2)
    print("| run | robot hours | wall s | node alive | RSS after warm-up (KiB) | RSS at the end | max | bad Range sent | bad TF sent | balanced accuracy | wall recall |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        s = r["score"]
        print("| %s | %.1f | %.0f | %s | %d | %d | %d | %d | %d | %.3f | %.3f |" % (
            "bad messages" if r["bad"] else "clean", r["robot_hours"], r["wall_s"], r["alive"], r["rss_warm_kib"],
            r["rss_end_kib"], r["rss_max_kib"], r["sent_bad"]["range"], r["sent_bad"]["tf"],
            s.get("balanced_accuracy", float("nan")), s.get("wall_recall", float("nan"))))
    for r in results:
        print("%s: %s; %d warning/error lines in the node's log" % ("bad messages" if r["bad"] else "clean", r["node_stats"], r["warnings"]))
    ok = all(r["alive"] and r["score"] for r in results)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
