"""A curve of the track (issue 52, its first part): the body of a curve of constant radius and
cant, run through at the scenario's speed, as the loads it puts on the car in the canted track
plane, in which the model is written.

In the track's plane, tilted by the cant angle theta (sin theta = cant / CANT_BASE_M), a mass
m running at V on radius R feels

- laterally, toward the outer rail: m (V^2 / R cos theta - g sin theta) (zero at the balance
  speed sqrt(g R tan theta); positive: a cant deficiency, negative: an excess);
- normal to the plane: m (g cos theta + V^2 / R sin theta), in place of its weight m g.

The earthquake moves the ground horizontally and vertically: in the track's plane its
horizontal motion u has the lateral component u cos theta and the normal one -/+ u sin theta
(``in_track_plane``), its vertical motion w the lateral one +/- w sin theta and the normal one
w cos theta.

Left out (not modelled yet): the transitions (clothoids, the cant's ramp and the twist); the
kinematics of curving (each body's yaw against the local radial direction, the curve's term
b / R of the wheelsets' longitudinal creepage, the versines between bodies). On R = 4,000 m
these are small by hand: a bogie's leading wheelset's angle of attack is about half its
wheelbase over R, 0.3 mrad, about 3 kN of creep force against the 50-80 kN of a flange at
the limit; they grow as 1 / R, so radii below MIN_RADIUS_M are refused.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from derail.constants import GRAVITY
from derail.errors import InputError, finite_number, known_keys
from derail.kernels import layout as L

#: the distance the cant is given over [m]: 1,500 mm, the rail heads' centres on 1,435 mm
#: gauge (the issue's check: R 4,000 m and 200 mm balance at about 260 km/h)
CANT_BASE_M = 1.5
#: the smallest radius taken [m]: below it the curving kinematics left out exceed about 5 %
#: of the flange force at the limit (an estimate by hand, above)
MIN_RADIUS_M = 2000.0
#: the largest cant taken [m] (Shinkansen lines: up to 200 mm)
MAX_CANT_M = 0.2
HANDS = ("left", "right")
#: the keys of ``[track.curve]``
CURVE_KEYS = ("radius", "cant", "hand", "entry_transition", "exit_transition")


@dataclasses.dataclass(frozen=True)
class Curve:
    """The body of a curve: radius [m], cant [m] and hand (``right``: it turns right, the
    left rail is the outer one, raised by the cant)."""

    radius_m: float
    cant_m: float
    hand: str

    @property
    def theta(self) -> float:
        """The cant angle [rad]."""
        return math.asin(self.cant_m / CANT_BASE_M)

    @property
    def outward(self) -> float:
        """The outer rail's side: +1 (left, a right-hand curve) or -1."""
        return 1.0 if self.hand == "right" else -1.0

    def lateral_acceleration(self, speed: float) -> float:
        """The lateral specific force in the track's plane [m/s^2], left positive (the
        model's +y), at ``speed`` [m/s]."""
        th = self.theta
        return self.outward * (speed ** 2 / self.radius_m * math.cos(th)
                               - GRAVITY * math.sin(th))

    def normal_gravity(self, speed: float) -> float:
        """The specific force pressing the car onto the track's plane [m/s^2]."""
        th = self.theta
        return GRAVITY * math.cos(th) + speed ** 2 / self.radius_m * math.sin(th)

    @property
    def balance_speed(self) -> float:
        """The speed [m/s] at which the lateral specific force vanishes."""
        return math.sqrt(GRAVITY * self.radius_m * math.tan(self.theta))

    def cant_deficiency(self, speed: float) -> float:
        """The cant deficiency [m] at ``speed`` (negative: a cant excess): the lateral
        specific force in the plane toward the outer rail in cant units, CANT_BASE a_y / g
        (zero at the balance speed; the practice's CANT_BASE V^2 / (g R) - cant to first
        order in the cant angle)."""
        return CANT_BASE_M * self.outward * self.lateral_acceleration(speed) / GRAVITY

    def in_track_plane(self, ttab: np.ndarray, inverse: bool = False) -> np.ndarray:
        """The track-motion table (rows layout.TT_*: the ground's horizontal and vertical
        motion) resolved into the track's plane (``inverse``: back to the ground's axes)."""
        th = -self.theta if inverse else self.theta
        c, s = math.cos(th), math.sin(th)
        sg = self.outward
        out = np.empty_like(ttab)
        for lat, ver in ((L.TT_LAT, L.TT_VER), (L.TT_LAT_V, L.TT_VER_V)):
            u, w = ttab[lat], ttab[ver]
            out[lat] = c * u + sg * s * w
            out[ver] = -sg * s * u + c * w
        return np.ascontiguousarray(out)

    def info(self, speed: float) -> dict:
        """What a run's info says of the curve (SI, the speeds also in km/h)."""
        return {"radius_m": self.radius_m, "cant_m": self.cant_m, "hand": self.hand,
                "cant_angle_rad": self.theta,
                "balance_speed_kmh": self.balance_speed * 3.6,
                "cant_deficiency_m": self.cant_deficiency(speed),
                "lateral_acceleration_m_s2": self.lateral_acceleration(speed)}


def curve_of(track: dict, path=None) -> Curve | None:
    """The scenario's ``[track.curve]`` checked (an InputError names the key and ``path``,
    the scenario's file), or None for straight track (no table, or an infinite radius)."""
    try:
        return _curve(track)
    except InputError as exc:
        raise InputError(str(exc), path=path) from None


def _curve(track: dict) -> Curve | None:
    spec = (track or {}).get("curve")
    if spec is None:
        return None
    known_keys(spec, CURVE_KEYS, "track.curve")
    r = spec.get("radius", math.inf)
    if not (finite_number(r) or r == math.inf) or not r > 0:
        raise InputError(f"track.curve.radius must be a radius in m (inf: straight), got {r!r}")
    if r == math.inf:
        return None
    if r < MIN_RADIUS_M:
        raise InputError(f"track.curve.radius must be at least {MIN_RADIUS_M:g} m, got {r:g}: "
                         "the kinematics of curving (the wheelsets' angle of attack, the "
                         "creepage of the curve) are not modelled yet (docs/track.md)")
    cant = spec.get("cant", 0.0)
    if not finite_number(cant) or not 0.0 <= cant <= MAX_CANT_M:
        raise InputError(f"track.curve.cant must be 0 to {MAX_CANT_M:g} m (over "
                         f"{CANT_BASE_M:g} m), got {cant!r}")
    hand = spec.get("hand", "right")
    if hand not in HANDS:
        raise InputError(f"track.curve.hand must be left or right, got {hand!r}")
    for key in ("entry_transition", "exit_transition"):
        if spec.get(key, 0.0) != 0.0:
            raise InputError(f"track.curve.{key}: the transitions are not modelled yet; the "
                             "run is in the body of the curve from its start (give 0)")
    return Curve(radius_m=float(r), cant_m=float(cant), hand=str(hand))
