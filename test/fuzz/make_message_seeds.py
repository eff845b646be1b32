#!/usr/bin/python3
"""Writes the seed corpus of the sonar_messages fuzz harness (test/fuzz/ros_harnesses.h):
usage: make_message_seeds.py DIR. Each seed drives a robot: transforms, then the messages
of its driver at the same stamps, in the harness input format."""
import struct, math, sys, os
out = sys.argv[1]
# The frame names of FieldReader::frame(), in its order.
N = {"odom":0,"base_link":1,"body":2,"sonar":3,"sonar_0":4,"sonar_5":5,"sonar_23":6,"/base_link":7,"map":8,"":9,"sonar_ring":10}
def f(x): return struct.pack('<f', x)
def frame(name): return bytes([N[name]])
def raw(name): return bytes([200, len(name)]) + name.encode()
def later(ms): return bytes([ms % 64])
def tf(parent, child, x, y, yaw, ms=0, static=False):
    return bytes([0]) + frame(parent) + frame(child) + later(ms) + f(x) + f(y) + f(0) + f(yaw) + bytes([1 if static else 0])
def rng(fr, r, ms=0):
    return bytes([1]) + (frame(fr) if fr in N else raw(fr)) + later(ms) + bytes([0]) + f(0.44) + f(0.15) + f(6.0) + f(r)
def cloud(fr, pts, ms=0, topic=0):
    b = bytes([2]) + frame(fr) + later(ms) + bytes([len(pts)])
    for p in pts: b += f(p[0]) + f(p[1]) + f(0.0)
    return b + bytes([topic])
def ring_points(n, radius, step_deg, r):
    pts = []
    for k in range(n):
        a = math.radians(k * step_deg)
        pts.append(((radius + r) * math.cos(a), (radius + r) * math.sin(a)))
    return pts
# B21, rflex clouds in frame body, TF odom -> body as the robot drives.
b = bytes([0])
for k in range(12):
    b += tf("odom", "body", 1.0 + 0.01 * k, 1.0, 0.0, ms=50)
    b += tf("odom", "body", 1.0 + 0.01 * k + 0.005, 1.0, 0.0, ms=50)
    b += cloud("body", ring_points(24, 0.26, 15, 1.0 + 0.013 * k), ms=0, topic=0)
open(os.path.join(out, "b21_rflex_clouds.bin"), "wb").write(b)
# P3-DX, RosAria: cloud frame "sonar" without a transform, odom -> base_link.
b = bytes([1])
for k in range(10):
    b += tf("odom", "base_link", 2.0, 1.0 + 0.01 * k, 0.5, ms=50)
    b += tf("odom", "base_link", 2.0, 1.0 + 0.01 * k + 0.005, 0.5, ms=50)
    b += cloud("sonar", ring_points(16, 0.2, 22.5, 0.8 + 0.05 * k), ms=0, topic=1)
open(os.path.join(out, "p3dx_rosaria_clouds.bin"), "wb").write(b)
# B21, one Range per sonar: static mounts, odom -> base_link, ranges (one +Inf, one NaN).
b = bytes([2])
b += tf("base_link", "sonar_0", 0.26, 0.0, 0.0, static=True)
b += tf("base_link", "sonar_5", 0.26 * math.cos(math.radians(75)), 0.26 * math.sin(math.radians(75)), math.radians(75), static=True)
for k in range(3):
    b += tf("odom", "base_link", 1.0, 1.0 + 0.005 * k, 0.01 * k, ms=50)
    b += tf("odom", "base_link", 1.0, 1.0 + 0.005 * k + 0.002, 0.01 * k, ms=50)
    for i in range(24):
        r = float('inf') if (k, i) == (1, 3) else (float('nan') if (k, i) == (2, 7) else 1.0 + 0.05 * i + 0.01 * k)
        b += rng("sonar_%d" % i, r, ms=0)
open(os.path.join(out, "b21_range.bin"), "wb").write(b)
