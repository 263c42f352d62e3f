"""Draw the built-in office floor (an occupancy grid in the ROS map_server format) and write it.

    python scripts/make_office_floor.py      # writes src/vulturenav/scenarios/maps/office-floor.{pgm,yaml}

A 30 m x 20 m floor at 0.05 m per cell (600 x 400 cells): outer walls, a corridor along the middle,
five rooms to the south and four to the north, each with a 1 m door to the corridor, desks, shelves
and a round table; unknown cells (grey) outside the building. Drawn here, not copied from any map.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

RES = 0.05
WIDTH, HEIGHT = 30.0, 20.0
FREE, OCCUPIED, UNKNOWN = 254, 0, 205  # map_server shades: white free, black occupied, grey unknown
WALL = 0.2
OUT = Path(__file__).resolve().parents[1] / "src" / "vulturenav" / "scenarios" / "maps"


def main(out: Path = OUT) -> None:
    """Draw the floor and write the PGM image and its map_server YAML into ``out``."""
    rows, cols = round(HEIGHT / RES), round(WIDTH / RES)
    img = np.full((rows, cols), UNKNOWN, dtype=np.uint8)
    ys, xs = (np.arange(rows)[::-1] + 0.5) * RES, (np.arange(cols) + 0.5) * RES  # image row 0 is the top

    def fill(x0, y0, x1, y1, shade=OCCUPIED):
        img[np.ix_((ys >= y0) & (ys <= y1), (xs >= x0) & (xs <= x1))] = shade

    def disc(cx, cy, r):
        img[np.hypot(xs[None, :] - cx, ys[:, None] - cy) <= r] = OCCUPIED

    x0, y0, x1, y1 = 0.5, 0.5, 29.5, 19.5  # the building
    fill(x0, y0, x1, y1, FREE)
    for a, b, c, d in ((x0, y0, x1, y0 + WALL), (x0, y1 - WALL, x1, y1), (x0, y0, x0 + WALL, y1), (x1 - WALL, y0, x1, y1)):
        fill(a, b, c, d)
    south, north = 8.5, 11.5  # the corridor between the two rows of rooms
    fill(x0, south - WALL / 2, x1, south + WALL / 2)
    fill(x0, north - WALL / 2, x1, north + WALL / 2)
    for x in (6.0, 12.0, 18.0, 24.0):  # partitions of the southern rooms
        fill(x - WALL / 2, y0, x + WALL / 2, south)
    for x in (8.0, 16.0, 22.0):  # partitions of the northern rooms
        fill(x - WALL / 2, north, x + WALL / 2, y1)
    for x in (4.2, 9.0, 13.0, 21.5, 27.0):  # one 1 m door per southern room
        fill(x, south - WALL, x + 1.0, south + WALL, FREE)
    for x in (2.0, 12.5, 17.0, 27.5):  # and per northern room
        fill(x, north - WALL, x + 1.0, north + WALL, FREE)
    for x, y in ((1.5, 6.0), (7.5, 2.0), (9.5, 5.5), (13.5, 2.0), (15.5, 6.0)):  # desks 1.6 m x 0.8 m
        fill(x, y, x + 1.6, y + 0.8)
    fill(18.8, 1.0, 23.2, 1.5)  # a long shelf along a southern wall
    fill(24.8, 3.0, 25.3, 7.0)  # a shelf in the south-east room
    for x, y in ((3.0, 14.0), (5.0, 16.5), (10.0, 13.5), (10.0, 17.0), (13.0, 15.5)):  # northern desks
        fill(x, y, x + 1.6, y + 0.8)
    disc(19.0, 15.5, 1.2)  # a round meeting table
    fill(23.5, 13.0, 24.3, 18.0)  # a partition screen in the north-east room
    out.mkdir(parents=True, exist_ok=True)
    (out / "office-floor.pgm").write_bytes(f"P5\n{cols} {rows}\n255\n".encode() + img.tobytes())
    (out / "office-floor.yaml").write_text(
        "# ROS map_server map, drawn by scripts/make_office_floor.py\n"
        "image: office-floor.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n", encoding="utf-8")


if __name__ == "__main__":
    main()
