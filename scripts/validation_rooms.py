#!/usr/bin/python3
"""Writes validation rooms (plant files) whose obstacles leave narrow passages to the walls.

Usage: validation_rooms.py OUT_DIR [--pockets]

Six rooms whose obstacles stand 0.75-1.0 m from a wall or in a corner, each smooth and rough,
with those gaps as their doorways; with --pockets four more, in which a box stands 0.95-1.05 m
from one wall and 0.5-0.7 m from another, so that the passage beside it leads into a pocket the
robot sees only from afar. They are validation data (never an evaluation seed or preset).
"""
import os
import sys

# name: room width and height, start, obstacles (box x0 y0 x1 y1 or cylinder cx cy r), doorways (name from to)
ROOMS = {
    "box-near-corner": (5.0, 4.0, (1.0, 2.0), [("box", 3.6, 0.8, 4.2, 1.5)],
                        [("box to south wall", (3.9, 0), (3.9, 0.8)), ("box to east wall", (4.2, 1.15), (5.0, 1.15))]),
    "box-by-north-wall": (7.0, 3.5, (4.0, 1.5), [("box", 1.0, 2.45, 1.8, 2.75)],
                          [("box to north wall", (1.4, 2.75), (1.4, 3.5)), ("box to west wall", (0, 2.6), (1.0, 2.6))]),
    "pillar-near-corner": (5.5, 5.0, (1.5, 1.5), [("cylinder", 4.4, 4.0, 0.25)],
                           [("pillar to north wall", (4.4, 4.25), (4.4, 5.0)), ("pillar to east wall", (4.65, 4.0), (5.5, 4.0))]),
    "two-boxes": (6.0, 4.0, (1.0, 3.0), [("box", 2.0, 1.2, 2.6, 2.0), ("box", 3.5, 1.2, 4.1, 2.0)],
                  [("between the boxes", (2.6, 1.6), (3.5, 1.6)), ("left box to south wall", (2.3, 0), (2.3, 1.2)),
                   ("right box to south wall", (3.8, 0), (3.8, 1.2))]),
    "box-in-corner-pocket": (5.5, 4.0, (3.5, 1.5), [("box", 0.6, 2.6, 1.3, 3.1)], [("box to north wall", (0.95, 3.1), (0.95, 4.0))]),
    "pillar-in-corner-pocket": (4.5, 5.5, (1.5, 3.5), [("cylinder", 3.55, 1.2, 0.3)], [("pillar to south wall", (3.55, 0), (3.55, 0.9))]),
}
POCKETS = {
    "box-over-east-pocket": (5.6, 4.0, (1.2, 2.5), [("box", 4.3, 0.95, 4.9, 1.5)], [("box to south wall", (4.6, 0), (4.6, 0.95))]),
    "box-over-west-pocket": (5.2, 4.4, (3.5, 2.5), [("box", 0.7, 1.0, 1.2, 1.6)], [("box to south wall", (0.95, 0), (0.95, 1.0))]),
    "box-under-north-pocket": (6.2, 4.2, (2.0, 1.5), [("box", 4.9, 2.4, 5.5, 3.25)], [("box to north wall", (5.2, 3.25), (5.2, 4.2))]),
    "box-beside-corner-gap": (5.0, 5.0, (2.0, 2.0), [("box", 0.95, 3.6, 1.6, 4.3)], [("box to west wall", (0, 3.95), (0.95, 3.95))]),
}


def write(out, name, w, h, start, obstacles, doors, surface):
    corners = [(0, 0), (w, 0), (w, h), (0, h)]
    lines = ["name: %s-%s" % (name, surface), 'description: "validation room: obstacles near the walls"', "walls:"]
    lines += ["  - {from: [%g, %g], to: [%g, %g], surface: %s}" % (corners[i] + corners[(i + 1) % 4] + (surface,)) for i in range(4)]
    cylinders = [o for o in obstacles if o[0] == "cylinder"]
    boxes = [o for o in obstacles if o[0] == "box"]
    if cylinders:
        lines.append("cylinders:")
        lines += ["  - {centre: [%g, %g], radius: %g, surface: %s}" % (c[1], c[2], c[3], surface) for c in cylinders]
    if boxes:
        lines.append("polygons:")
        for _, x0, y0, x1, y1 in boxes:
            lines.append("  - {points: [[%g, %g], [%g, %g], [%g, %g], [%g, %g], [%g, %g]], surface: %s}" %
                         (x0, y0, x1, y0, x1, y1, x0, y1, x0, y0, surface))
    lines.append("start: [%g, %g, 0]" % start)
    lines.append("doorways:")
    lines += ["  - {name: %s, from: [%g, %g], to: [%g, %g]}" % (n, a[0], a[1], b[0], b[1]) for n, a, b in doors]
    with open(os.path.join(out, "room-%s-%s.yaml" % (name, surface)), "w") as f:
        f.write("\n".join(lines) + "\n")


def main(argv):
    if len(argv) not in (2, 3) or argv[1].startswith("-") or (len(argv) == 3 and argv[2] != "--pockets"):
        sys.stderr.write(__doc__)
        return 2
    out = argv[1]
    os.makedirs(out, exist_ok=True)
    rooms = dict(ROOMS, **POCKETS) if len(argv) == 3 else ROOMS
    for name, (w, h, start, obstacles, doors) in rooms.items():
        for surface in ("smooth", "rough"):
            write(out, name, w, h, start, obstacles, doors, surface)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
