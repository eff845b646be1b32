#!/usr/bin/env python3
"""Scores the headings a pose graph used against the true path.

Usage: scripts/pose_graph_errors.py [--help] MAP_DIR TRUE_PATH [MAP_DIR TRUE_PATH ...]

MAP_DIR is the output of 'sonar_nn map --correct-poses --pose-graph' (its pose_graph.g2o and
trajectory.txt); TRUE_PATH the simulated run's truth_path.txt. For every constraint the graph
used between two sub-maps (odometry, matches, loop closures, the walls' directions), the
relative heading it states is compared with the true relative heading of the two sub-maps'
middle rings (their times from trajectory.txt, the true poses interpolated in TRUE_PATH). A
walls'-directions constraint joins the frames of two sub-maps' walls; it is scored between the
sub-maps themselves, so its error includes each sub-map's own bias in its walls' directions.
Prints, per kind over all the runs given, the count, the RMS and mean error in degrees and how
many lie beyond 5 degrees.
"""
import bisect
import math
import sys


def usage(out):
    out.write(__doc__)


def fail(message):
    sys.stderr.write("pose_graph_errors.py: %s\n" % message)
    sys.exit(2)


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def load_path(path):
    """'t x y phi' lines ('#' comments) as (times, headings)."""
    times, headings = [], []
    try:
        with open(path) as f:
            for number, line in enumerate(f, 1):
                line = line.strip()
                if not line or line.startswith("#"):
                    continue
                fields = line.split()
                try:
                    t, phi = float(fields[0]), float(fields[3])
                except (ValueError, IndexError):
                    fail("%s:%d: expected 't x y phi'" % (path, number))
                if times and t < times[-1]:
                    fail("%s:%d: time goes backwards" % (path, number))
                times.append(t)
                headings.append(phi)
    except OSError as e:
        fail("%s: %s" % (path, e.strerror))
    except UnicodeDecodeError:
        fail("%s: not a text file of 't x y phi' lines" % path)
    if not times:
        fail("%s: no poses" % path)
    return times, headings


def heading_at(path, t):
    times, headings = path
    i = bisect.bisect_left(times, t)
    if i <= 0:
        return headings[0]
    if i >= len(times):
        return headings[-1]
    u = (t - times[i - 1]) / (times[i] - times[i - 1]) if times[i] > times[i - 1] else 0.0
    return headings[i - 1] + u * wrap(headings[i] - headings[i - 1])


# The comment g2o files from 'sonar_nn map' put before each kind of constraint.
KINDS = [("odometry", "odometry between"), ("match", "a correlative match between"), ("loop", "a correlative match closing"),
         ("directions", "the walls' directions"), ("plane", "an echo plane"), ("frame", "a sub-map to the frame")]


def load_graph(path):
    """Sub-map middle rings by vertex, and the edges as (kind, from, to, dphi)."""
    rings, edges, kind = {}, [], None
    try:
        with open(path) as f:
            for number, line in enumerate(f, 1):
                if line.startswith("# sub-map "):
                    head, ring = line.rsplit(" ", 1)
                    rings[int(head.split()[2].rstrip(":"))] = int(ring)
                elif line.startswith("# "):
                    kind = next((k for k, text in KINDS if line[2:].startswith(text)), kind)
                elif line.startswith("EDGE_SE2"):
                    fields = line.split()
                    if len(fields) != 12 or kind is None:
                        fail("%s:%d: not an EDGE_SE2 line of 'sonar_nn map'" % (path, number))
                    edges.append((kind, int(fields[1]), int(fields[2]), float(fields[5])))
    except OSError as e:
        fail("%s: %s (made by 'sonar_nn map --correct-poses --pose-graph')" % (path, e.strerror))
    except (UnicodeDecodeError, ValueError):
        fail("%s: not a g2o file of 'sonar_nn map'" % path)
    return rings, edges


def main(argv):
    if any(a in ("-h", "--help") for a in argv):
        usage(sys.stdout)
        return 0
    if any(a.startswith("-") for a in argv):
        sys.stderr.write("pose_graph_errors.py: unknown option '%s'\n" % next(a for a in argv if a.startswith("-")))
        usage(sys.stderr)
        return 2
    if not argv or len(argv) % 2:
        sys.stderr.write("pose_graph_errors.py: give MAP_DIR TRUE_PATH pairs\n")
        usage(sys.stderr)
        return 2
    errors = {}
    for map_dir, truth_file in zip(argv[0::2], argv[1::2]):
        truth = load_path(truth_file)
        ring_times = load_path(map_dir + "/trajectory.txt")[0]
        rings, edges = load_graph(map_dir + "/pose_graph.g2o")
        submap_of = dict((v, v) for v in rings)
        for kind, a, b, _ in edges:
            if kind == "frame":
                submap_of[b] = a
        true_heading = {}
        for v, ring in rings.items():
            if ring >= len(ring_times):
                fail("%s: sub-map %d's ring %d is beyond trajectory.txt's %d rings" % (map_dir, v, ring, len(ring_times)))
            true_heading[v] = heading_at(truth, ring_times[ring])
        for kind, a, b, dphi in edges:
            if kind in ("frame", "plane"):
                continue  # a tie to a frame is no relative heading; a plane constrains an offset
            i, k = submap_of.get(a), submap_of.get(b)
            if i is None or k is None:
                fail("%s: an edge joins vertices %d and %d, not sub-maps or their frames" % (map_dir, a, b))
            errors.setdefault(kind, []).append(math.degrees(wrap(dphi - (true_heading[k] - true_heading[i]))))
    print("| constraint | count | RMS error (deg) | mean (deg) | beyond 5 deg |")
    print("|---|---|---|---|---|")
    for kind, _ in KINDS:
        e = errors.get(kind)
        if e:
            print("| %s | %d | %.2f | %+.2f | %d |" % (kind, len(e), math.sqrt(sum(x * x for x in e) / len(e)), sum(e) / len(e),
                                                      sum(1 for x in e if abs(x) > 5.0)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
