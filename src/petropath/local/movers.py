"""Moving obstacles (people, carts) for local-planning runs: :class:`MovingObstacle`.

A mover walks its waypoints (world metres, y up, as the rest of :mod:`petropath.local`) at a
constant speed, piecewise linearly, from ``start_s`` on (negative: it was walking before the run
began); before that it stands at its first waypoint. A patrolling mover walks back and forth
along its waypoints for ever, any other stops at its last one. Its position at any time is exact
(:meth:`MovingObstacle.position_at`).

Movers ignore the robot. The robot sees a mover whose disc comes within its sensor range and,
by default, is in its line of sight past the true map's blocked cells
(:meth:`MoverPrediction.in_sight`; ``SimParams.mover_line_of_sight``), and knows its position
and velocity at that instant; it predicts the mover at constant velocity
(:class:`MoverPrediction`), which is what DWA checks its roll-outs and its braking against
(:func:`petropath.local.dwa.dwa_step`). Movers are never written into the map the robot knows.

:func:`place_moving_obstacles` puts seeded people and carts on straight routes across the
robot's global path through free space (the disc swept along the route keeps its radius from
every blocked cell centre, exactly), their ends away from the path, timed to cross about when
the robot passes, and already walking when the run begins (a mover that sets off unforeseen
next to the robot is a surprise its constant-velocity prediction cannot foresee).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numba import njit

from petropath._validate import check_flag, check_number, check_reals, refuse_unknown_fields, show
from petropath.errors import InvalidParameter
from petropath.geometry import segment_free_kernel
from petropath.maps.grid import GridMap, check_grid
from petropath.robot import Robot, as_robot

__all__ = [
    "MOVER_KINDS",
    "MoverKind",
    "MoverPrediction",
    "MoverScenario",
    "MovingObstacle",
    "mover_positions",
    "place_moving_obstacles",
]


@refuse_unknown_fields()
@dataclass(frozen=True)
class MoverKind:
    """The size and pace of one kind of mover, for :func:`place_moving_obstacles`.

    Attributes
    ----------
    name : str
        The label (``MovingObstacle.kind``).
    radius_m : float
        Radius of its disc, metres.
    speed_mps : (float, float)
        Walking speeds drawn uniformly from this range, m/s.
    """

    name: str
    radius_m: float
    speed_mps: tuple[float, float]


#: the kinds the placer knows: a person (0.25 m, 1.0-1.4 m/s) and a cart (0.4 m, 0.6-0.8 m/s)
MOVER_KINDS: Mapping[str, MoverKind] = MappingProxyType(
    {
        "person": MoverKind("person", 0.25, (1.0, 1.4)),
        "cart": MoverKind("cart", 0.4, (0.6, 0.8)),
    }
)
_MAX_WAYPOINTS = 10_000


@refuse_unknown_fields()
@dataclass(frozen=True, eq=False)
class MovingObstacle:
    """A disc that walks its waypoints at constant speed, ignoring the robot.

    Parameters
    ----------
    waypoints_m : array_like, shape (k, 2)
        The route, world metres (y up), k in [2, 10000]; finite, consecutive points distinct.
    speed_mps : float
        Walking speed, m/s, in (0, 100].
    radius_m : float
        Radius of its disc, metres, in (0, 100].
    kind : str
        A label such as ``"person"`` or ``"cart"`` (1-32 characters).
    start_s : float
        It stands at its first waypoint until this time, seconds, in [-1e6, 1e6]; a negative time
        means it set off before the run began (it is walking at t = 0).
    patrol : bool
        Walk back and forth along the waypoints for ever (True, default), or stop at the last.

    Raises
    ------
    InvalidParameter
        When a value is out of its range; the message names the field and the range.
    """

    waypoints_m: np.ndarray
    speed_mps: float
    radius_m: float
    kind: str = "person"
    start_s: float = 0.0
    patrol: bool = True

    def __post_init__(self) -> None:
        s = object.__setattr__
        try:
            wp = np.array(self.waypoints_m, dtype=float)
        except (TypeError, ValueError, OverflowError):  # OverflowError: 10**400
            raise InvalidParameter(
                f"waypoints_m must be a (k, 2) array of numbers, got {type(self.waypoints_m).__name__}",
                field="waypoints_m",
            ) from None
        if wp.ndim != 2 or wp.shape[1] != 2 or not (2 <= len(wp) <= _MAX_WAYPOINTS):
            raise InvalidParameter(
                f"waypoints_m must have shape (k, 2) with k in [2, {_MAX_WAYPOINTS}], got shape {wp.shape}",
                field="waypoints_m",
            )
        if not np.isfinite(wp).all() or np.abs(wp).max() > _MAX_COORD_M:
            # (|x| up to 1e308 passed, and a leg of 2e308 m made the mover's position nan)
            raise InvalidParameter(
                f"waypoints_m must be finite numbers within +-{_MAX_COORD_M:g} m", field="waypoints_m"
            )
        seg = np.hypot(*np.diff(wp, axis=0).T)
        if not (seg > 0).all():
            k = int(np.flatnonzero(seg <= 0)[0])
            raise InvalidParameter(
                f"waypoints_m must not repeat a point: waypoints {k} and {k + 1} are equal", field="waypoints_m"
            )
        wp.setflags(write=False)
        s(self, "waypoints_m", wp)
        s(self, "speed_mps", check_number("speed_mps", self.speed_mps, lo=0, lo_open=True, hi=100.0))
        s(self, "radius_m", check_number("radius_m", self.radius_m, lo=0, lo_open=True, hi=100.0))
        s(self, "start_s", check_number("start_s", self.start_s, lo=-1e6, hi=1e6))
        if not isinstance(self.kind, str) or not (1 <= len(self.kind) <= 32):
            raise InvalidParameter(f"kind must be a label of 1-32 characters, got {self.kind!r}", field="kind")
        s(self, "patrol", check_flag("patrol", self.patrol))
        arc = np.concatenate([[0.0], np.cumsum(seg)])
        arc.setflags(write=False)
        s(self, "_arc_m", arc)
        unit = np.diff(wp, axis=0) / seg[:, None]
        unit.setflags(write=False)
        s(self, "_unit", unit)

    @property
    def length_m(self) -> float:
        """Length of the route, metres."""
        return float(self._arc_m[-1])

    def _along(self, t_s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Arc length along the route (m), direction of travel (+1, -1, 0 at rest) and segment
        index at times ``t_s``; the direction is right-continuous (it turns at the end instant)."""
        t = np.asarray(t_s, dtype=float)
        walked = self.speed_mps * np.maximum(t - self.start_s, 0.0)
        length = self.length_m
        if self.patrol:
            u = np.mod(walked, 2.0 * length)
            back = u >= length
            s = np.where(back, 2.0 * length - u, u)
            sign = np.where(back, -1.0, 1.0)
        else:
            s = np.minimum(walked, length)
            back = np.zeros(s.shape, bool)
            sign = np.where(walked >= length, 0.0, 1.0)
        sign = np.where(t < self.start_s, 0.0, sign)
        last = len(self._unit) - 1
        # forwards the segment that starts at s, backwards the one that ends there
        seg = np.where(
            back,
            np.searchsorted(self._arc_m, s, side="left") - 1,
            np.searchsorted(self._arc_m, s, side="right") - 1,
        )
        return s, sign, np.clip(seg, 0, last)

    def position_at(self, t_s: np.ndarray | float) -> np.ndarray:
        """Centre at times ``t_s`` (seconds, any shape), world metres: shape ``t_s.shape + (2,)``."""
        s, _, _ = self._along(t_s)
        wp = self.waypoints_m
        return np.stack([np.interp(s, self._arc_m, wp[:, 0]), np.interp(s, self._arc_m, wp[:, 1])], axis=-1)

    def velocity_at(self, t_s: np.ndarray | float) -> np.ndarray:
        """Velocity at times ``t_s`` (right-continuous: at a waypoint, the next segment's), m/s:
        shape ``t_s.shape + (2,)``; zero before ``start_s`` and after stopping at the end."""
        _, sign, seg = self._along(t_s)
        return (sign * self.speed_mps)[..., None] * self._unit[seg]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "kind": self.kind,
            "waypoints_m": self.waypoints_m.tolist(),
            "speed_mps": self.speed_mps,
            "radius_m": self.radius_m,
            "start_s": self.start_s,
            "patrol": self.patrol,
        }


def mover_positions(movers: tuple[MovingObstacle, ...], t_s: np.ndarray | float) -> np.ndarray:
    """True centres of every mover at times ``t_s``: shape ``(M,) + t_s.shape + (2,)``, metres.

    Raises InvalidParameter (field ``movers`` or ``t_s``) when ``movers`` is not a tuple or list
    of :class:`MovingObstacle` or ``t_s`` is not real numbers."""
    if not isinstance(movers, (tuple, list)) or not all(isinstance(m, MovingObstacle) for m in movers):
        raise InvalidParameter(f"movers must be a tuple of MovingObstacle, got {show(movers, 60)}", field="movers")
    t = check_reals("t_s", t_s)
    if not movers:
        return np.zeros((0, *t.shape, 2))
    return np.stack([m.position_at(t) for m in movers])


@njit(cache=True, nogil=True)
def _in_sight_kernel(blocked, ex, ey, centres, radii):  # pragma: no cover - compiled
    """For each disc (cell units): is one of the rays from ``(ex, ey)`` to its centre and to the
    ends of its diameter square to that ray free?"""
    keep = np.zeros(centres.shape[0], np.bool_)
    for k in range(centres.shape[0]):
        cx, cy = centres[k, 0], centres[k, 1]
        dx, dy = cx - ex, cy - ey
        n = np.sqrt(dx * dx + dy * dy)
        sx, sy = (-dy * radii[k] / n, dx * radii[k] / n) if n > 0 else (0.0, 0.0)
        for f in (0.0, 1.0, -1.0):
            if segment_free_kernel(blocked, ex, ey, cx + f * sx, cy + f * sy):
                keep[k] = True
                break
    return keep


@dataclass(frozen=True, eq=False)
class MoverPrediction:
    """The movers the robot sees at one instant, predicted at constant velocity.

    Attributes
    ----------
    position_m : ndarray, shape (M, 2)
        Centres when seen, metres.
    velocity_mps : ndarray, shape (M, 2)
        Velocities when seen, m/s.
    radius_m : ndarray, shape (M,)
        Disc radii, metres.
    index : ndarray of int, shape (M,)
        Which of the simulation's movers each one is.
    """

    position_m: np.ndarray
    velocity_mps: np.ndarray
    radius_m: np.ndarray
    index: np.ndarray

    @classmethod
    def seen(
        cls, movers: tuple[MovingObstacle, ...], t_s: float, robot_m: np.ndarray, range_m: float
    ) -> MoverPrediction:
        """The movers whose disc lies within ``range_m`` of ``robot_m`` (metres) at ``t_s``."""
        p = mover_positions(movers, t_s).reshape(-1, 2)
        r = np.array([m.radius_m for m in movers], dtype=float)
        near = np.flatnonzero(np.hypot(*(p - robot_m).T) - r <= range_m)
        u = np.array([movers[k].velocity_at(t_s) for k in near], dtype=float).reshape(-1, 2)
        return cls(p[near], u, r[near], near)

    def in_sight(self, grid: GridMap, robot_m: np.ndarray) -> MoverPrediction:
        """The movers of this prediction that a sensor at ``robot_m`` (metres) sees past the
        blocked cells of ``grid``: one of three rays, to the mover's centre and to the two ends
        of its diameter square to the ray, is free by the closed-supercover rule of
        :mod:`petropath.geometry` (a ray that grazes a blocked cell's corner is blocked)."""
        if not len(self):
            return self
        eye = grid.world_to_cells(np.asarray(robot_m, dtype=float).reshape(1, 2))[0]
        keep = _in_sight_kernel(grid.blocked, eye[0], eye[1], grid.world_to_cells(self.position_m),
                                self.radius_m / grid.resolution_m)  # fmt: skip
        return MoverPrediction(self.position_m[keep], self.velocity_mps[keep], self.radius_m[keep], self.index[keep])

    def __len__(self) -> int:
        return len(self.radius_m)

    @property
    def max_speed_mps(self) -> float:
        """The fastest seen mover's speed, m/s (0 when none)."""
        return float(np.hypot(*self.velocity_mps.T).max()) if len(self) else 0.0

    def clearance_m(self, points_m: np.ndarray, tau_s: np.ndarray | float) -> np.ndarray:
        """Distance from each point to the nearest predicted mover disc at its time (centre
        distance minus the mover's radius: compare it with the robot's radius), metres.

        Parameters
        ----------
        points_m : ndarray, shape (..., 2)
            Robot centres, metres.
        tau_s : ndarray or float
            Seconds after the sighting, broadcastable to ``points_m.shape[:-1]``.

        Returns
        -------
        ndarray, shape ``points_m.shape[:-1]``
            ``inf`` where nothing is seen.
        """
        pts = np.asarray(points_m, dtype=float)
        if not len(self):
            return np.full(pts.shape[:-1], np.inf)
        tau = np.broadcast_to(np.asarray(tau_s, dtype=float), pts.shape[:-1])[..., None]  # (..., 1)
        dx = pts[..., 0:1] - (self.position_m[:, 0] + self.velocity_mps[:, 0] * tau)  # (..., M)
        dy = pts[..., 1:2] - (self.position_m[:, 1] + self.velocity_mps[:, 1] * tau)
        return (np.hypot(dx, dy) - self.radius_m).min(axis=-1)


@dataclass(frozen=True, eq=False)
class MoverScenario:
    """Seeded movers across a path (:func:`place_moving_obstacles`).

    Attributes
    ----------
    movers : tuple of MovingObstacle
        The placed movers.
    requested : dict of str to int
        How many of each kind were asked for; fewer are placed where no valid route was found.
    seed : int
        The random seed.
    """

    movers: tuple[MovingObstacle, ...]
    requested: Mapping[str, int]
    seed: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "seed": self.seed,
            "requested": dict(self.requested),
            "n_placed": len(self.movers),
            "movers": [m.as_dict() for m in self.movers],
        }


def _blocked_centres(grid: GridMap) -> np.ndarray:
    """World centres of the blocked cells and of the ring of cells around the map (off the map
    counts as blocked), shape (K, 2)."""
    rc = np.argwhere(grid.padded_blocked != 0) - 1
    return grid.cells_to_world(rc[:, ::-1])


class _CentresByX:
    """Blocked centres sorted by x, to take the few near a point: the placer's free-space test
    went over every blocked centre of the map per draw (20 + 20 movers on a 200 m plant map with
    a million blocked cells took 21 s)."""

    def __init__(self, centres: np.ndarray) -> None:
        order = np.argsort(centres[:, 0], kind="stable")
        self.centres = np.ascontiguousarray(centres[order])
        self.xs = self.centres[:, 0].copy()

    def near(self, c: np.ndarray, half_m: float) -> np.ndarray:
        """The centres in the square of half-side ``half_m`` around ``c``."""
        i0 = np.searchsorted(self.xs, c[0] - half_m, side="left")
        i1 = np.searchsorted(self.xs, c[0] + half_m, side="right")
        band = self.centres[i0:i1]
        return band[np.abs(band[:, 1] - c[1]) <= half_m]


def _free_reach_m(centres: np.ndarray, c: np.ndarray, d: np.ndarray, radius_m: float) -> float:
    """How far a disc of ``radius_m`` centred at ``c`` can slide along the unit vector ``d``
    before it first contains a blocked centre, metres (exact: the first entry of the ray into a
    disc of that radius around any centre; 0 when it contains one already)."""
    rel = centres - c
    along = rel @ d
    d2 = np.einsum("ij,ij->i", rel, rel)
    if (d2 < radius_m * radius_m).any():
        return 0.0
    inside = radius_m * radius_m - (d2 - along * along)
    hit = (inside > 0) & (along > 0)
    if not hit.any():
        return math.inf
    return float((along[hit] - np.sqrt(inside[hit])).min())


def _point_to_polyline_m(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from each point ``(N, 2)`` to the polyline ``(K, 2)``, metres."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    ap = points[:, None, :] - a[None, :, :]
    u = np.clip(np.einsum("nkj,kj->nk", ap, ab) / L2, 0.0, 1.0)
    closest = a[None] + u[..., None] * ab[None]
    return np.hypot(*(points[:, None, :] - closest).transpose(2, 0, 1)).min(axis=1)


#: waypoints lie within this many metres of the origin
_MAX_COORD_M = 1e6
#: the placer's draws in all ((people + carts) x max_tries) at most: 1000 + 1000 movers at 200
#: tries took 24 s, and 1000 at 100,000 tries would have taken hours; 100,000 draws take about 6 s
_MAX_DRAWS = 100_000


def place_moving_obstacles(
    grid: GridMap,
    path_m: np.ndarray,
    *,
    people: int = 0,
    carts: int = 0,
    seed: int = 0,
    robot: Robot | None = None,
    reach_m: tuple[float, float] = (1.5, 3.0),
    end_clear_m: float = 1.25,
    keep_out_m: float = 1.0,
    max_angle_deg: float = 30.0,
    timing_jitter_s: float = 1.5,
    patrol: bool = True,
    max_tries: int = 200,
) -> MoverScenario:
    """Place seeded people and carts on straight routes across a path through free space.

    Each mover gets a crossing point on the path (slots spread along its arc length, at least
    ``keep_out_m`` from either end), a direction within ``max_angle_deg`` of the path's normal, and
    a route reaching ``reach_m`` (drawn uniformly, and never farther than free space allows) to
    either side. The route is kept only when the mover's disc swept along it keeps its radius
    from every blocked cell centre of ``grid`` (and the ring off the map), exactly; both ends lie
    at least ``end_clear_m`` from the whole path (a mover turns or stops there, which its
    constant-velocity prediction does not foresee); and the route keeps both discs apart from the
    robot at the path's start and goal. It walks from a random end, timed to reach the path about
    when the robot, at top speed, would (give or take ``timing_jitter_s``), and is already walking
    at t = 0 (``start_s <= 0``): a patrolling mover is put that far into its round, any other
    sets off at once where it would have had to wait.

    Parameters
    ----------
    grid : GridMap
        The world the movers walk in: the true map, with any temporary obstacles
        (``TemporaryScenario.true_map``). Placed on the fixed map alone, people walked through
        the temporary obstacles, which also hid them from the robot's line of sight.
    path_m : ndarray, shape (K, 2)
        The robot's global path, world metres, start first (e.g.
        ``grid.cells_to_world(TemporaryScenario.reference_path)``); fewer than 2 points: no movers.
    people, carts : int
        How many of each kind (:data:`MOVER_KINDS`), in [0, 1000].
    seed : int
        Seed of ``numpy.random.default_rng``.
    robot : Robot, optional
        Its radius keeps the start and goal clear, its top speed times the crossings. Default
        :class:`petropath.Robot()`.
    reach_m : (float, float)
        Length of the route on either side of the crossing point, metres, 0 < low <= high.
    end_clear_m, keep_out_m : float
        See above; metres, >= 0.
    max_angle_deg : float
        Largest angle between a route and the path's normal, degrees, in [0, 80].
    timing_jitter_s : float
        Seconds, >= 0.
    patrol : bool
        The movers walk back and forth (True) or stop at their route's end.
    max_tries : int
        Draws allowed per mover before it is left out, >= 1.

    Returns
    -------
    MoverScenario
        People first, then carts.

    Raises
    ------
    InvalidParameter
        For a bad count, range, robot or path (not of shape (K, 2), or off the map), or more
        than 100,000 draws in all ((people + carts) x max_tries: 500 movers at the default 200).
    InvalidMap
        When ``grid`` is not a GridMap.
    """
    robot = as_robot(robot)
    people = check_number("people", people, lo=0, hi=1000, integer=True)
    carts = check_number("carts", carts, lo=0, hi=1000, integer=True)
    seed = check_number("seed", seed, lo=0, integer=True)
    try:
        lo, hi = (float(check_number("reach_m", r, lo=0, lo_open=True, hi=1e4)) for r in reach_m)
    except (TypeError, ValueError):  # not a sequence, or not of two
        raise InvalidParameter(f"reach_m must be a pair (low, high), got {reach_m!r}", field="reach_m") from None
    if lo > hi:
        raise InvalidParameter(f"reach_m must be (low, high) with low <= high, got {reach_m!r}", field="reach_m")
    end_clear_m = check_number("end_clear_m", end_clear_m, lo=0, hi=1e4)
    keep_out_m = check_number("keep_out_m", keep_out_m, lo=0, hi=1e4)
    max_angle = math.radians(check_number("max_angle_deg", max_angle_deg, lo=0, hi=80))
    timing_jitter_s = check_number("timing_jitter_s", timing_jitter_s, lo=0, hi=1e4)
    max_tries = check_number("max_tries", max_tries, lo=1, hi=100_000, integer=True)
    if (people + carts) * max_tries > _MAX_DRAWS:
        raise InvalidParameter(
            f"(people + carts) x max_tries must be at most {_MAX_DRAWS:,} draws, "
            f"got ({people} + {carts}) x {max_tries}",
            field="max_tries",
        )
    check_grid(grid)
    try:
        path = np.array(path_m, dtype=float)
    except (TypeError, ValueError, OverflowError):  # OverflowError: 10**400
        raise InvalidParameter(
            f"path_m must be a (K, 2) array of metres, got {type(path_m).__name__}", field="path_m"
        ) from None
    if path.ndim != 2 or path.shape[1] != 2:
        raise InvalidParameter(f"path_m must have shape (K, 2), got shape {path.shape}", field="path_m")
    requested = {"person": people, "cart": carts}
    if len(path) and np.isfinite(path).all():
        lo_m = np.asarray(grid.origin_m, dtype=float)
        hi_m = lo_m + np.array([grid.width, grid.height]) * grid.resolution_m
        if (path < lo_m).any() or (path > hi_m).any():
            raise InvalidParameter("path_m leaves the map (world metres, on this map)", field="path_m")
    if len(path) >= 2:
        path = path[np.concatenate([[True], np.hypot(*np.diff(path, axis=0).T) > 0])]
    if len(path) < 2 or not np.isfinite(path).all():
        return MoverScenario((), requested, seed)

    rng = np.random.default_rng(seed)
    centres = _CentresByX(_blocked_centres(grid))
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
    ends = path[[0, -1]]
    kinds = ["person"] * people + ["cart"] * carts
    s_lo, s_hi = keep_out_m, arc[-1] - keep_out_m
    placed: list[MovingObstacle] = []
    if kinds and s_hi > s_lo:
        edges = np.linspace(s_lo, s_hi, len(kinds) + 1)
        for i, name in enumerate(kinds):
            kind = MOVER_KINDS[name]
            for _ in range(max_tries):
                c, d, s = _draw_crossing(rng, path, arc, (edges[i], edges[i + 1]), max_angle)
                # a disc first touches a centre within hi of c only if the centre lies within
                # hi + 2 radii of c along either axis; farther ones cannot shorten a drawn reach
                near = centres.near(c, hi * (1 + 1e-6) + 2.0 * kind.radius_m + 1e-6)
                a_free = _free_reach_m(near, c, -d, kind.radius_m)
                b_free = _free_reach_m(near, c, d, kind.radius_m)
                a = min(float(rng.uniform(lo, hi)), a_free * (1 - 1e-9))
                b = min(float(rng.uniform(lo, hi)), b_free * (1 - 1e-9))
                if a < lo or b < lo:
                    continue
                route = np.array([c - a * d, c + b * d])
                if _point_to_polyline_m(route, path).min() < end_clear_m:
                    continue
                # neither the robot at its start nor at its goal is in the way of the route
                if _point_to_polyline_m(ends, route).min() < kind.radius_m + robot.radius_m + 0.2:
                    continue
                if rng.random() < 0.5:
                    route, a = route[::-1], b
                speed = round(float(rng.uniform(*kind.speed_mps)), 3)
                leave_s = s / robot.max_speed_mps - a / speed + rng.uniform(-timing_jitter_s, timing_jitter_s)
                # walking at t = 0 already: a patrol whole rounds earlier, a single walk at once
                round_s = 2.0 * (a + b) / speed
                start_s = float(np.mod(leave_s, round_s) - round_s) if patrol else min(float(leave_s), 0.0)
                placed.append(
                    MovingObstacle(
                        waypoints_m=route,
                        speed_mps=speed,
                        radius_m=kind.radius_m,
                        kind=kind.name,
                        start_s=round(start_s, 3),
                        patrol=patrol,
                    )
                )
                break
    return MoverScenario(tuple(placed), requested, seed)


def _draw_crossing(
    rng: np.random.Generator, path: np.ndarray, arc: np.ndarray, slot: tuple[float, float], max_angle: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """A crossing point on the path (no repeated points) within the arc-length ``slot``, a unit
    crossing direction within ``max_angle`` (radians) of the path's normal there, and the point's
    arc length."""
    s = float(rng.uniform(*slot))
    k = int(np.clip(np.searchsorted(arc, s, side="right") - 1, 0, len(path) - 2))
    tangent = path[k + 1] - path[k]
    c = path[k] + tangent * (s - arc[k]) / (arc[k + 1] - arc[k])
    angle = math.atan2(tangent[1], tangent[0]) + 0.5 * math.pi + rng.uniform(-max_angle, max_angle)
    return c, np.array([math.cos(angle), math.sin(angle)]), s
