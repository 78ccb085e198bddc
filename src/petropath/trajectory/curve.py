"""The geometry of a drivable route: straight lines, clothoid ramps and circular arcs, with pivots
between them.

Coordinates are cell units of the map (``(x, y)``, y down, a cell's centre at integer
coordinates); :mod:`petropath.trajectory.build` turns them into world metres (y up). A
:class:`Curve` is tangent-continuous except at its pivots, where the robot stops and turns in
place by the given angle. Between a line and an arc the curvature changes along a clothoid
(:class:`Clothoid`, curvature linear in arc length), so the yaw rate ``v k`` changes at a finite
rate instead of jumping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Line", "Arc", "Clothoid", "Curve"]

#: Gauss-Legendre nodes and weights on [-1, 1]: the clothoid's position integral (a smooth
#: integrand; its heading turns by at most pi/2 over a ramp) to about 1e-13 cells
_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)


@dataclass(frozen=True)
class Line:
    """The segment ``a -> b`` (cells), heading ``atan2(b - a)`` unless ``heading`` (rad) is given:
    a line a rounding error long (1e-8 cells between two bends) is driven along its neighbours'
    tangent, not along the direction between two points that close."""

    a: tuple[float, float]
    b: tuple[float, float]
    heading: float | None = None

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
        h = math.atan2(self.b[1] - self.a[1], self.b[0] - self.a[0]) if self.heading is None else self.heading
        return np.full(len(np.atleast_1d(u)), h)

    def curvature_at(self, u: np.ndarray) -> np.ndarray:
        """Signed curvature, 1/cell, at fractions ``u``."""
        return np.zeros(len(np.atleast_1d(u)))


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

    def curvature_at(self, u: np.ndarray) -> np.ndarray:
        return np.full(len(np.atleast_1d(u)), self.curvature)


@dataclass(frozen=True)
class Clothoid:
    """A curvature ramp: from ``start`` with heading ``heading0`` (cell frame, rad), the signed
    curvature (1/cell) changes linearly from ``k0`` to ``k1`` over ``length_cells``.

    Heading at arc length ``s``: ``heading0 + k0 s + (k1 - k0) s^2 / (2 L)``; the position is its
    integral (Fresnel integrals, evaluated by Gauss-Legendre quadrature).
    """

    start: tuple[float, float]
    heading0: float
    k0: float
    k1: float
    length_cells: float

    @property
    def length(self) -> float:
        return self.length_cells

    @property
    def curvature(self) -> float:
        """The signed curvature of largest magnitude on the ramp, 1/cell (what caps the speed)."""
        return self.k0 if abs(self.k0) >= abs(self.k1) else self.k1

    @property
    def sharpness(self) -> float:
        """|dk/ds|, 1/cell^2."""
        return abs(self.k1 - self.k0) / self.length_cells

    def _heading(self, s: np.ndarray) -> np.ndarray:
        return self.heading0 + self.k0 * s + (self.k1 - self.k0) * s * s / (2.0 * self.length_cells)

    def point_at(self, u: np.ndarray) -> np.ndarray:
        s = np.asarray(u, float).reshape(-1) * self.length_cells
        t = 0.5 * s[:, None] * (_GL_X[None, :] + 1.0)  # quadrature nodes on [0, s]
        th = self._heading(t)
        w = 0.5 * s[:, None] * _GL_W[None, :]
        return np.asarray(self.start) + np.column_stack([(w * np.cos(th)).sum(1), (w * np.sin(th)).sum(1)])

    def heading_at(self, u: np.ndarray) -> np.ndarray:
        return self._heading(np.asarray(u, float).reshape(-1) * self.length_cells)

    def curvature_at(self, u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, float).reshape(-1)
        return self.k0 + (self.k1 - self.k0) * u


@dataclass(frozen=True)
class Curve:
    """Parts driven one after the other, and the pivot at each junction.

    ``pivots_rad[j]`` is the signed in-place turn before part ``j`` (``len(parts) + 1`` values;
    0 where the parts join smoothly; the first and last are 0). ``reverse[j]`` says that part
    ``j`` is driven backwards (the robot faces against the direction of travel; empty: every part
    forwards); where it changes, the robot stops (a cusp).
    """

    parts: tuple[Line | Arc | Clothoid, ...]
    pivots_rad: tuple[float, ...]
    reverse: tuple[bool, ...] = ()

    @property
    def length(self) -> float:
        return float(sum(p.length for p in self.parts))

    def is_reverse(self, j: int) -> bool:
        """Whether part ``j`` is driven backwards."""
        return bool(self.reverse[j]) if self.reverse else False

    def is_cusp(self, j: int) -> bool:
        """Whether the robot stops to change direction before part ``j``."""
        return 0 < j < len(self.parts) and self.is_reverse(j) != self.is_reverse(j - 1)

    @property
    def cusps(self) -> int:
        """Number of changes of direction (stops to shift between forwards and reverse)."""
        return sum(1 for j in range(1, len(self.parts)) if self.is_cusp(j))

    @property
    def stops(self) -> int:
        """Number of stops on the way: pivots (to turn in place) and cusps."""
        return sum(1 for a in self.pivots_rad if a != 0.0) + self.cusps
