"""Split a task region by orthant of motion about the start.

Certified pieces are convex (or multilinear in the set-point within one
orthant), so a task region is certified exactly when each of its parts in a
closed orthant is, and a part is certified when its vertices (corners) are.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np

from certify.bounds import Orthant, orthants
from certify.shapes import Box, Prism, TaskRegion

if TYPE_CHECKING:
    from shapely.geometry import Polygon as ShapelyPolygon


def _box_parts(lower: np.ndarray, upper: np.ndarray,
               start: np.ndarray) -> list[tuple[Orthant, np.ndarray, np.ndarray]]:
    parts = []
    for q in orthants(len(start)):
        lo = np.where(np.asarray(q) > 0, np.maximum(lower, start), lower)
        hi = np.where(np.asarray(q) > 0, upper, np.minimum(upper, start))
        if np.all(hi > lo):
            parts.append((q, lo, hi))
    return parts


def _corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array(list(itertools.product(*zip(lo, hi, strict=True))))


def _polygon_parts(shape: ShapelyPolygon,
                   start: np.ndarray) -> list[tuple[Orthant, np.ndarray]]:
    import shapely
    from shapely.geometry import Polygon as ShapelyPolygon
    xmin, ymin, xmax, ymax = shape.bounds
    x0, y0 = start
    parts = []
    for q in orthants(2):
        rect = (x0 if q[0] > 0 else min(xmin, x0), y0 if q[1] > 0 else min(ymin, y0),
                max(xmax, x0) if q[0] > 0 else x0, max(ymax, y0) if q[1] > 0 else y0)
        if not (rect[0] < rect[2] and rect[1] < rect[3]):
            continue
        part = shapely.clip_by_rect(shape, *rect)
        if part.is_empty or not part.area > 0:
            continue
        geoms = getattr(part, "geoms", [part])
        coords = [np.asarray(g.exterior.coords)[:-1] for g in geoms
                  if isinstance(g, ShapelyPolygon) and g.area > 0]
        parts.append((q, np.vstack(coords)))
    return parts


def split_by_orthant(task: TaskRegion, start: np.ndarray) -> list[tuple[Orthant, np.ndarray]]:
    """The parts of ``task`` in each closed orthant about ``start`` with positive
    measure, as (orthant, vertices of that part).

    A part of a non-convex polygon may be non-convex; only its vertices are
    returned, which is all a convex piece needs to contain it.
    """
    start = np.asarray(start, dtype=float)
    if isinstance(task, Box):
        return [(q, _corners(lo, hi)) for q, lo, hi in _box_parts(task.lower, task.upper,
                                                                    start)]
    if isinstance(task, Prism):
        parts = []
        z_parts = _box_parts(np.array([task.depth[0]]), np.array([task.depth[1]]), start[2:])
        for q_xy, verts in _polygon_parts(task.base.to_shapely(), start[:2]):
            for q_z, lo, hi in z_parts:
                corners = np.vstack([np.column_stack([verts, np.full(len(verts), z)])
                                     for z in (lo[0], hi[0])])
                parts.append(((*q_xy, *q_z), corners))
        return parts
    return _polygon_parts(task.to_shapely(), start)
