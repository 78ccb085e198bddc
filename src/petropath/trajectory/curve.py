"""The geometry of a drivable route: straight lines and circular arcs, with pivots between them.

Coordinates are cell units of the map (``(x, y)``, y down, a cell's centre at integer
coordinates); :mod:`petropath.trajectory.build` turns them into world metres (y up). A
:class:`Curve` is tangent-continuous except at its pivots, where the robot stops and turns in
place by the given angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Line", "Arc", "Curve"]


@dataclass(frozen=True)
class Line:
    """The segment ``a -> b`` (cells)."""

    a: tuple[float, float]
    b: tuple[float, float]

    @property
    def length(self) -> float:
        return math.hypot(self.b[0] - self.a[0], self.b[1] - self.a[1])

    @property
    def curvature(self) -> float:
        """Signed curvature in the cell frame, 1/cell (0 for a line)."""
        return 0.0

    def point_at(self, u: np.ndarray) -> np.ndarray:
        """Points at fractions ``u`` in [0, 1] of the length, ``(K, 2)``."""
        a, b = np.asarray(self.a), np.asarray(self.b)
        return a + np.asarray(u, float)[:, None] * (b - a)

    def heading_at(self, u: np.ndarray) -> np.ndarray:
        """Direction of travel in the cell frame, radians, at fractions ``u``."""
        return np.full(len(np.atleast_1d(u)), math.atan2(self.b[1] - self.a[1], self.b[0] - self.a[0]))


@dataclass(frozen=True)
class Arc:
    """``centre + radius (cos phi, sin phi)`` for ``phi`` from ``phi0`` through ``phi0 + sweep`` (cells, rad)."""

    centre: tuple[float, float]
    radius: float
    phi0: float
    sweep: float

    @property
    def length(self) -> float:
        return self.radius * abs(self.sweep)

    @property
    def curvature(self) -> float:
        """Signed curvature in the cell frame, 1/cell (positive when ``phi`` grows)."""
        return math.copysign(1.0 / self.radius, self.sweep)

    def point_at(self, u: np.ndarray) -> np.ndarray:
        phi = self.phi0 + np.asarray(u, float) * self.sweep
        return np.asarray(self.centre) + self.radius * np.column_stack([np.cos(phi), np.sin(phi)])

    def heading_at(self, u: np.ndarray) -> np.ndarray:
        phi = self.phi0 + np.asarray(u, float) * self.sweep
        return phi + math.copysign(0.5 * math.pi, self.sweep)


@dataclass(frozen=True)
class Curve:
    """Parts driven one after the other, and the pivot at each junction.

    ``pivots_rad[j]`` is the signed in-place turn before part ``j`` (``len(parts) + 1`` values;
    0 where the parts join smoothly; the first and last are 0).
    """

    parts: tuple[Line | Arc, ...]
    pivots_rad: tuple[float, ...]

    @property
    def length(self) -> float:
        return float(sum(p.length for p in self.parts))

    @property
    def stops(self) -> int:
        """Number of pivots (stops to turn in place)."""
        return sum(1 for a in self.pivots_rad if a != 0.0)
