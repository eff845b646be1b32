#!/usr/bin/env python3
"""Fails (exit 1) when a source or header of one area includes a header of an area above
it, or of an unknown area. Usage: check_layers.py SOURCE_DIR AREA... (lowest first)."""
import os
import re
import sys


def main():
    root, order = sys.argv[1], sys.argv[2:]
    rank = {area: i for i, area in enumerate(order)}
    problems = []
    for top, depth in (("src", 1), (os.path.join("include", "sonar_nn_mapping"), 2)):
        for directory, _, files in os.walk(os.path.join(root, top)):
            parts = os.path.relpath(directory, root).split(os.sep)
            if len(parts) <= depth:
                continue
            area = parts[depth]
            if area not in rank:
                problems.append("%s: unknown area '%s' (known: %s)" % (directory, area, ", ".join(order)))
                continue
            for name in files:
                path = os.path.join(directory, name)
                with open(path, errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        m = re.match(r'\s*#\s*include\s+"sonar_nn_mapping/([a-z_]+)/', line)
                        if not m or m.group(1) == area:
                            continue
                        used = m.group(1)
                        if used not in rank:
                            problems.append("%s:%d: includes unknown area '%s'" % (os.path.relpath(path, root), number, used))
                        elif rank[used] > rank[area]:
                            problems.append("%s:%d: area '%s' includes '%s', which is above it (order: %s)" %
                                            (os.path.relpath(path, root), number, area, used, " < ".join(order)))
    for p in problems:
        print("layer check: " + p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
