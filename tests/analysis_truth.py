"""Ground truth for the analysis's tests, independent of the distance formulas.

The surface of a node is the zero set of its field (that is what the shape *is*); its
points are found by brute force: the field sampled on a fine grid, every grid edge
whose ends differ in sign bisected to 1e-12. Distances to that point cloud never
undercut the true distance (every cloud point is a surface point), so

* the ball test (NUMERICS.md) "no surface point inside the ball of radius |f(p)|
  around p" fails only on real violations: a cloud point nearer than |f(p)|;
* an exact field must reach the cloud's distance up to the cloud's gap (one grid cell
  diagonal), checked only where the nearest surface cannot lie outside the window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from sdflang import reference
from sdflang.analysis import Box, NodeAnalysis

WINDOW = 1.2  # half-size of the window where infinite shapes are sampled


@dataclass
class Truth:
    """The surface's point cloud in a window, and the window's geometry."""

    cloud: np.ndarray
    tree: cKDTree
    lo: np.ndarray
    hi: np.ndarray
    gap: float

    def distance(self, points: np.ndarray) -> np.ndarray:
        return self.tree.query(points)[0]

    def trusted(self, points: np.ndarray, distances: np.ndarray) -> np.ndarray:
        """Points whose nearest surface point cannot lie outside the window."""
        room = np.minimum(points - self.lo, self.hi - points).min(axis=1)
        return distances + self.gap < room


def window_of(box: Box, dim: int, margin: float = 0.25, limit: float = WINDOW) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([max(v - margin, -limit) if math.isfinite(v) else -limit for v in box.lo[:dim]])
    hi = np.array([min(v + margin, limit) if math.isfinite(v) else limit for v in box.hi[:dim]])
    return lo, hi


def field(node, points: np.ndarray, time: float = 0.0, corrections=None) -> np.ndarray:
    return reference.distance(node, points, time, corrections=corrections)


def surface(node, lo: np.ndarray, hi: np.ndarray, cells: int, time: float = 0.0, finest=None) -> Truth:
    """The zero set of the node's field inside [lo, hi], by grid sign changes and bisection.

    ``finest``: per axis, the largest cell size (a third of the shape's thinnest extent).
    """
    dim = len(lo)
    counts = np.maximum((cells * (hi - lo) / (hi - lo).max()).astype(int), 8)
    if finest is not None:
        counts = np.maximum(counts, np.minimum(np.ceil((hi - lo) / finest), 400).astype(int))
    axes = [np.linspace(lo[k], hi[k], counts[k] + 1) for k in range(dim)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    values = field(node, grid.reshape(-1, dim), time).reshape(grid.shape[:-1])
    found = []
    for axis in range(dim):
        first = [slice(None)] * dim
        second = [slice(None)] * dim
        first[axis] = slice(None, -1)
        second[axis] = slice(1, None)
        va, vb = values[tuple(first)], values[tuple(second)]
        change = (va < 0) != (vb < 0)
        a = grid[tuple(first)][change]
        b = grid[tuple(second)][change]
        fa = va[change]
        for _ in range(42):
            mid = (a + b) / 2
            fm = field(node, mid, time)
            left = (fm < 0) == (fa < 0)
            a = np.where(left[:, None], mid, a)
            fa = np.where(left, fm, fa)
            b = np.where(left[:, None], b, mid)
        point = (a + b) / 2
        # A sign change across a jump of the field (not a zero) converges to the jump: drop it.
        zero = np.abs(field(node, point, time)) < 1e-7
        found.append(point[zero])
    cloud = np.concatenate(found) if found else np.zeros((0, dim))
    gap = float(np.linalg.norm((hi - lo) / counts))
    return Truth(cloud, cKDTree(cloud) if len(cloud) else None, lo, hi, gap)


def analytic_segment(a, b, count: int = 20000) -> np.ndarray:
    t = np.linspace(0.0, 1.0, count)[:, None]
    return np.asarray(a, dtype=np.float64) * (1 - t) + np.asarray(b, dtype=np.float64) * t


def probes(truth: Truth, count: int, seed: int) -> np.ndarray:
    """Points around the shape: uniform in the window, and near the surface."""
    rng = np.random.default_rng(seed)
    dim = len(truth.lo)
    uniform = rng.uniform(truth.lo, truth.hi, (count, dim))
    if len(truth.cloud) == 0:
        return uniform
    picks = truth.cloud[rng.integers(0, len(truth.cloud), count)]
    directions = rng.normal(size=(count, dim))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    near = picks + directions * rng.uniform(1e-3, 0.15, (count, 1))
    points = np.concatenate([uniform, near])
    return points[np.all((points >= truth.lo) & (points <= truth.hi), axis=1)]


@dataclass
class Report:
    """What a node's check measured."""

    ratio: float  # max |f(p)| / d(p, surface) sampled
    gradient: float  # max |f(p) - f(q)| / |p - q| over pairs with q on the surface
    lipschitz: float

    @property
    def tightness(self) -> float:
        return max(self.ratio, self.gradient) / self.lipschitz


def check_node(info: NodeAnalysis, truth: Truth, points: np.ndarray, corrections=None, time: float = 0.0,
               exact_checks: bool = True) -> Report:
    """Check a node's class and L against the truth; return the sampled ratios."""
    node = info.node
    all_points = points
    all_d = truth.distance(points)
    if info.region is not None:
        # a deform whose Jacobian is bounded near its surface only: its L holds inside
        # that box (the guard of its correction handles the rest, checked below)
        inside_region = np.all((points >= np.array(info.region.lo)) & (points <= np.array(info.region.hi)), axis=1)
        points = points[inside_region]
    f = field(node, points, time)
    d = truth.distance(points)
    keep = d > 1e-6
    f, d, points = f[keep], d[keep], points[keep]
    slack = 1e-9 + 1e-9 * np.abs(f)
    # bound sides: the ball of radius |f(p)| holds no surface point
    for side, mask in (("outside", f > 0), ("inside", f < 0)):
        kind = getattr(info, side)
        if kind in ("exact", "bound"):
            bad = mask & (np.abs(f) > d + slack)
            assert not bad.any(), (f"{side} claimed {kind}, but |f| = {np.abs(f)[bad][:3]} > distance to the surface "
                                   f"{d[bad][:3]} at {points[bad][:3].tolist()}")
        if kind == "exact" and exact_checks:
            trusted = mask & truth.trusted(points, d)
            short = trusted & (np.abs(f) < d - truth.gap)
            assert not short.any(), (f"{side} claimed exact, but |f| = {np.abs(f)[short][:3]} < distance "
                                     f"{d[short][:3]} at {points[short][:3].tolist()}")
    lipschitz = info.lipschitz
    if info.region_limited and info.region is None:
        # above a region-limited deform the raw L holds only near it: check the correction only
        return _check_corrected(node, all_points, all_d, corrections, time, Report(0.0, 0.0, lipschitz))
    ratio = float(np.max(np.abs(f) / d)) if len(f) else 0.0
    assert ratio <= lipschitz * (1 + 1e-9) + 1e-9, f"|f|/d = {ratio} exceeds L = {lipschitz}"
    # pairs (p, q) with q on the surface, p at small and large distances from it
    rng = np.random.default_rng(7)
    q = truth.cloud[rng.integers(0, len(truth.cloud), 4000)]
    directions = rng.normal(size=q.shape)
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    p = q + directions * np.exp(rng.uniform(np.log(1e-4), np.log(0.3), (len(q), 1)))
    if info.region is not None:
        p = np.clip(p, np.array(info.region.lo), np.array(info.region.hi))
    fq = field(node, q, time)
    fp = field(node, p, time)
    gradient = float(np.max(np.abs(fp - fq) / np.linalg.norm(p - q, axis=1)))
    assert gradient <= lipschitz * (1 + 1e-6) + 1e-9, f"|f(p) - f(q)| / |p - q| = {gradient} exceeds L = {lipschitz}"
    return _check_corrected(node, all_points, all_d, corrections, time, Report(ratio, gradient, lipschitz))


def _check_corrected(node, points, d, corrections, time, report: Report) -> Report:
    """The ball test for the locally corrected field, at every probe."""
    if corrections is None:
        return report
    keep = d > 1e-6
    points, d = points[keep], d[keep]
    corrected = field(node, points, time, corrections)
    bad = np.abs(corrected) > d + 1e-9 + 1e-9 * np.abs(corrected)
    assert not bad.any(), (f"after correction |f| = {np.abs(corrected)[bad][:3]} > distance {d[bad][:3]} at "
                           f"{points[bad][:3].tolist()}")
    raw = field(node, points, time)
    assert np.all(np.sign(corrected) == np.sign(raw)), "the correction changed a sign"
    return report
