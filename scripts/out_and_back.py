"""How far apart the two passes of a run driven out and back put the same wall points.

Imported by the evaluation scripts: wall_gap(truth_path, trajectory, xs, wall_ys) takes the true
path (truth_path.txt) and a trajectory a map was made with (trajectory.txt: t x y phi per ring),
splits the run where it comes furthest along x (the turn), and for each wall point (x, y) takes
each pass's pose nearest it along x: the pose error there (estimated pose times the inverse of
the true one) moves the point, and the distance between where the two passes put it is the gap.
Returns the mean and the largest gap.
"""
import math


def load_poses(path):
    """Rows of t x y phi (further columns ignored), comments and blank lines skipped."""
    return [[float(v) for v in line.split()[:4]] for line in open(path) if line.strip() and not line.startswith("#")]


def wall_gap(truth_path, trajectory, xs, wall_ys):
    truth = load_poses(truth_path)

    def true_at(t):
        lo, hi = 0, len(truth) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if truth[mid][0] <= t:
                lo = mid
            else:
                hi = mid
        a, b = truth[lo], truth[hi]
        f = 0.0 if b[0] == a[0] else min(1.0, max(0.0, (t - a[0]) / (b[0] - a[0])))
        return [a[k] + f * (b[k] - a[k]) for k in range(1, 4)]

    def placed(est, tru, w):  # where the pose error est * tru^-1 puts the true world point w
        dx, dy = w[0] - tru[0], w[1] - tru[1]
        c, s = math.cos(tru[2]), math.sin(tru[2])
        qx, qy = c * dx + s * dy, -s * dx + c * dy
        c, s = math.cos(est[2]), math.sin(est[2])
        return (est[0] + c * qx - s * qy, est[1] + s * qx + c * qy)

    pairs = [(true_at(p[0]), p[1:4]) for p in load_poses(trajectory)]
    turn = max(range(len(pairs)), key=lambda k: pairs[k][0][0])
    passes = (pairs[:turn], pairs[turn:])
    worst, total, n = 0.0, 0.0, 0
    for x in xs:
        near = [min(ps, key=lambda q: abs(q[0][0] - x)) for ps in passes]
        for wy in wall_ys:
            a, b = placed(near[0][1], near[0][0], (x, wy)), placed(near[1][1], near[1][0], (x, wy))
            d = math.hypot(a[0] - b[0], a[1] - b[1])
            worst, total, n = max(worst, d), total + d, n + 1
    return total / n, worst
