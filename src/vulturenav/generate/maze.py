"""``maze``: perfect mazes (one way between any two cells) on a grid of walls, of several cell sizes.

Each scene draws a cell size from ``cell_sizes``; the grid has ``round(width / cell)`` x
``round(height / cell)`` cells (at least 2 x 2) and is carved by the recursive backtracker (long
winding corridors, few branches) or by Wilson's algorithm (a uniform spanning tree: many short
dead ends), as ``algorithm`` says ("mixed" alternates by drawing one per scene). The robot starts at
the centre of the bottom-left cell and the goal is the centre of the top-right one. Collinear wall
pieces are merged into one wall; the outer walls are walls too (the world's bounds lie
``margin`` outside them). Corridors are ``cell - thickness`` wide. With ``braid`` > 0 the maze is no
longer perfect: that share of its dead ends is opened into a neighbouring cell (a braided maze, with
loops; Walter Pullen's "braid" operation), drawn after the carving, so ``braid: 0`` gives the same
mazes as before the parameter existed.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from vulturenav.generate.base import Fraction, Params, Positive, sections, wall


class MazeParams(Params):
    """Parameters of the ``maze`` family."""

    width: Annotated[float, Field(ge=1)] = 8.0
    height: Annotated[float, Field(ge=1)] = 6.0
    cell_sizes: Annotated[tuple[Positive, ...], Field(min_length=1)] = (1.0, 1.5, 2.0)
    thickness: Positive = 0.1
    algorithm: Literal["backtracker", "wilson", "mixed"] = "mixed"
    margin: Positive = 0.5
    braid: Fraction = 0.0  # share of dead ends opened into a neighbour (0: a perfect maze)


def backtracker(rng: np.random.Generator, rows: int, cols: int) -> set[frozenset]:
    """The open passages (pairs of cells) of a perfect maze carved by the recursive backtracker."""
    seen, stack, open_ = {(0, 0)}, [(0, 0)], set()
    while stack:
        r, c = stack[-1]
        nxt = [(r + dr, c + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
               if 0 <= r + dr < rows and 0 <= c + dc < cols and (r + dr, c + dc) not in seen]
        if not nxt:
            stack.pop()
            continue
        cell = nxt[int(rng.integers(len(nxt)))]
        open_.add(frozenset(((r, c), cell)))
        seen.add(cell)
        stack.append(cell)
    return open_


def wilson(rng: np.random.Generator, rows: int, cols: int) -> set[frozenset]:
    """The open passages of a perfect maze drawn uniformly by Wilson's loop-erased random walks."""
    cells = [(r, c) for r in range(rows) for c in range(cols)]
    in_tree, open_ = {cells[0]}, set()
    for cell in cells[1:]:
        nxt, walk = {}, cell
        while walk not in in_tree:  # a random walk; remembering the last exit erases loops
            r, c = walk
            options = [(r + dr, c + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
                       if 0 <= r + dr < rows and 0 <= c + dc < cols]
            nxt[walk] = options[int(rng.integers(len(options)))]
            walk = nxt[walk]
        walk = cell
        while walk not in in_tree:
            in_tree.add(walk)
            open_.add(frozenset((walk, nxt[walk])))
            walk = nxt[walk]
    return open_


def braid(rng: np.random.Generator, open_: set[frozenset], rows: int, cols: int, share: float) -> set[frozenset]:
    """``open_`` with each dead end (a cell with one passage), in a random order, opened with probability
    ``share`` into a neighbour it has no passage to (a neighbouring dead end first): loops appear."""
    degree = {(r, c): 0 for r in range(rows) for c in range(cols)}
    for pair in open_:
        for cell in pair:
            degree[cell] += 1
    out = set(open_)
    ends = [cell for cell in degree if degree[cell] == 1]
    for k in rng.permutation(len(ends)):
        cell = ends[int(k)]
        if degree[cell] != 1 or rng.random() >= share:  # no longer a dead end: opened from its neighbour
            continue
        r, c = cell
        shut = [(r + dr, c + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= r + dr < rows and 0 <= c + dc < cols and frozenset((cell, (r + dr, c + dc))) not in out]
        if not shut:
            continue
        pick = [q for q in shut if degree[q] == 1] or shut
        other = pick[int(rng.integers(len(pick)))]
        out.add(frozenset((cell, other)))
        degree[cell] += 1
        degree[other] += 1
    return out


def _runs(flags: list[bool]) -> list[tuple[int, int]]:
    """(first, last + 1) of each run of True in ``flags``."""
    out, begin = [], None
    for i, f in enumerate([*flags, False]):
        if f and begin is None:
            begin = i
        elif not f and begin is not None:
            out.append((begin, i))
            begin = None
    return out


def maze_walls(open_: set[frozenset], rows: int, cols: int, cell: float, t: float) -> list[tuple]:
    """Wall segments (a, b) of the maze, collinear pieces merged, each extended by t/2 to close corners."""
    out = []
    for k in range(rows + 1):  # horizontal lines y = k cell, pieces above column c
        flags = [k in (0, rows) or frozenset(((k - 1, c), (k, c))) not in open_ for c in range(cols)]
        out += [((a * cell - t / 2, k * cell), (b * cell + t / 2, k * cell)) for a, b in _runs(flags)]
    for k in range(cols + 1):  # vertical lines x = k cell
        flags = [k in (0, cols) or frozenset(((r, k - 1), (r, k))) not in open_ for r in range(rows)]
        out += [((k * cell, a * cell - t / 2), (k * cell, b * cell + t / 2)) for a, b in _runs(flags)]
    return out


def build(rng: np.random.Generator, p: MazeParams) -> dict:
    """One maze scene as scenario data (without name, description and tags)."""
    cell = float(p.cell_sizes[int(rng.integers(len(p.cell_sizes)))])
    cols, rows = max(2, round(p.width / cell)), max(2, round(p.height / cell))
    algorithm = p.algorithm if p.algorithm != "mixed" else ("backtracker", "wilson")[int(rng.integers(2))]
    open_ = (backtracker if algorithm == "backtracker" else wilson)(rng, rows, cols)
    if p.braid > 0:
        open_ = braid(rng, open_, rows, cols, p.braid)
    start, goal = (cell / 2, cell / 2), ((cols - 0.5) * cell, (rows - 0.5) * cell)
    m = p.margin
    data = sections(p, (-m, -m, cols * cell + m, rows * cell + m), start, goal)
    data["obstacles"] = [wall(a, b, p.thickness) for a, b in maze_walls(open_, rows, cols, cell, p.thickness)]
    data["description"] = f"{rows} x {cols} cells of {cell:g} m, {algorithm}" + (f", braided {p.braid:g}" if p.braid else "")
    return data
