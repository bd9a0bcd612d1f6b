"""The hard cases of tests/hard/: reading a case file's directives (see tests/test_hard_cases.py)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HARD = Path(__file__).parent / "hard"
CASES = sorted(HARD.glob("*.sdf"))


@dataclass(frozen=True)
class HardCase:
    name: str
    text: str
    points: np.ndarray
    times: tuple[float, ...]
    tolerance: float
    relative: float
    render: float | None  # the largest fraction of pixels whose hit/miss may differ, if rendered
    normals: float | None  # the largest mean angle (degrees) of the rendered normals from the field's
    underestimation: float  # the largest fraction of pixels lost to the step limit (thesis 6.2.1)
    warnings: tuple[str, ...] = ()  # the beginnings of the warnings the case is meant to get


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def load_case(path: Path) -> HardCase:
    text = path.read_text()
    points, times, tolerance, relative, render, normals, underestimation = [], (0.5,), None, 0.0, None, None, 0.005
    warnings = []
    for line in text.splitlines():
        match = re.match(r"//\s*@(\w+)\s+(.*)$", line.strip())
        if not match:
            continue
        key, value = match.groups()
        if key == "points":
            for item in value.split(";"):
                points.append([float(v) for v in re.findall(_NUMBER, item)])
        elif key == "times":
            times = tuple(float(v) for v in value.split())
        elif key == "tolerance":
            tolerance = float(value)
        elif key == "relative":
            relative = float(value)
        elif key == "render":
            render = float(value)
        elif key == "normals":
            normals = float(value)
        elif key == "underestimation":
            underestimation = float(value)
        elif key == "warning":
            warnings.append(value.strip())
        else:
            raise AssertionError(f"{path.name}: unknown directive @{key}")
    assert tolerance is not None, f"{path.name} states no @tolerance"
    return HardCase(path.stem, text, np.array(points, dtype=np.float64), times, tolerance, relative, render, normals, underestimation,
                    tuple(warnings))


def probe_points(case: HardCase, seed: int = 0) -> np.ndarray:
    """The hard points, each moved by 1e-6 and 1e-3 of the scene's extent along every axis,
    and a random cloud over their bounding box (grown by half), as float32 values."""
    points = case.points
    dim = points.shape[1]
    extent = max(float(np.max(np.abs(points))), 1e-30)
    offsets = [np.zeros(dim)]
    for step in (1e-6, 1e-3):
        for axis in range(dim):
            for sign in (-1.0, 1.0):
                offset = np.zeros(dim)
                offset[axis] = sign * step * extent
                offsets.append(offset)
    near = (points[:, None, :] + np.array(offsets)[None, :, :]).reshape(-1, dim)
    low, high = points.min(axis=0), points.max(axis=0)
    middle, half = (low + high) / 2, np.maximum((high - low) / 2, 0.05 * extent) * 1.5
    cloud = np.random.default_rng(seed).uniform(middle - half, middle + half, (2048, dim))
    return np.concatenate([near, cloud]).astype(np.float32).astype(np.float64)
