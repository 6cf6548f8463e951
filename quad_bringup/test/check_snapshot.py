#!/usr/bin/env python3
"""Checks RViz snapshots of a mission bag (rviz_snapshot): each PNG must show the 3-D view rendered,
with the planned path (blue), the flown path of the body (green) and the target or meeting point
(red/orange) in it. Prints what it counted; exits 1 naming the first snapshot that lacks something."""
import sys

from PIL import Image

# Marker and path colours of config/grasp.rviz and rviz_markers.cpp (RGB 0-255) and a tolerance.
WANTED = {
    "planned path (blue)": ((26, 102, 255), 60),
    "flown body path (green)": ((80, 230, 120), 60),
    "target / meeting point (red, orange)": ((230, 60, 25), 70),
}
MIN_PIXELS = 40


def count(image, colour, tolerance):
    r0, g0, b0 = colour
    return sum(n for n, (r, g, b) in image.getcolors(1 << 24)
               if abs(r - r0) + abs(g - g0) + abs(b - b0) <= tolerance)


def main(paths):
    if not paths:
        print("check_snapshot: no PNG given")
        return 1
    status = 0
    for path in paths:
        image = Image.open(path).convert("RGB")
        distinct = len(image.getcolors(1 << 24))
        counts = {name: count(image, c, tol) for name, (c, tol) in WANTED.items()}
        print("%s: %dx%d, %d colours, %s" % (path, image.width, image.height, distinct,
                                              ", ".join("%s %d px" % kv for kv in counts.items())))
        if distinct < 50:
            print("  FAILED: nearly uniform: the 3-D view was not rendered")
            status = 1
        for name, n in counts.items():
            if n < MIN_PIXELS:
                print("  FAILED: no %s" % name)
                status = 1
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
