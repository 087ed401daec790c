"""A curve of the track (issue 52): radius, cant, hand, and where it lies along the line with
its transitions (clothoids, the cant ramped linearly with the curvature), run through at the
scenario's speed. The kernel writes each car in a frame that follows the track
(``derail.kernels.curving``); this module checks the scenario's ``[track.curve]``, fills the
kernel's slots and says what the curve's body does to a car.

In the body's plane, tilted by the cant angle theta (sin theta = cant / CANT_BASE_M), a mass
m running at V on radius R feels

- laterally, toward the outer rail: m (V^2 / R cos theta - g sin theta) (zero at the balance
  speed sqrt(g R tan theta); positive: a cant deficiency, negative: an excess);
- normal to the plane: m (g cos theta + V^2 / R sin theta), in place of its weight m g.

The earthquake moves the ground horizontally and vertically: in the body's plane its
horizontal motion u has the lateral component u cos theta and the normal one -/+ u sin theta
(``in_track_plane``), its vertical motion w the lateral one +/- w sin theta and the normal one
w cos theta; in a transition the kernel turns it on into the car's frame.

Without ``start`` the run is in the curve's body from its start (no transitions); with it the
entry transition begins ``start`` metres along the line (the front wheelset starts at 0), the
body of ``length`` follows, then the exit transition. Radii below MIN_RADIUS_M are refused:
the contact tables are computed for a wheelset without yaw.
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
#: the smallest radius taken [m]: the contact tables are computed for a wheelset without yaw;
#: on 1,000 m a leading wheelset's angle of attack (half the wheelbase over R) is 1.25 mrad,
#: which moves a flange contact (tan 60 deg r0 psi) less than 1 mm ahead of the axle
MIN_RADIUS_M = 1000.0
#: the largest cant taken [m] (Shinkansen lines: up to 200 mm)
MAX_CANT_M = 0.2
HANDS = ("left", "right")
#: the half length [m] over which each kink of a transition's ramps is rounded on a rigid rail
#: support (the paper's): a rail on ballast rounds a kink in its support's level over its
#: bending length 1 / beta = (4 EI / D)^(1/4), 0.9 m for EI_z 6.36 MN m^2 (the model's rail)
#: and D 40 MN/m^2 (Esveld, Modern Railway Track: track moduli 20-100 MN/m^2; 0.7-1.0 m);
#: unrounded, the kink steps the rail's rise rate and rings the wheels' contact
ROUNDING_M = 0.9
#: the keys of ``[track.curve]``
CURVE_KEYS = ("radius", "cant", "hand", "start", "length", "entry_transition",
              "exit_transition", "rounding")


@dataclasses.dataclass(frozen=True)
class Curve:
    """A curve: radius [m], cant [m] and hand (``right``: it turns right, the left rail is the
    outer one, raised by the cant); the entry transition's start along the line [m] (None:
    the run is in the body from its start), the body's length and the transitions'."""

    radius_m: float
    cant_m: float
    hand: str
    start_m: float | None = None
    length_m: float = math.inf
    entry_m: float = 0.0
    exit_m: float = 0.0
    rounding_m: float | None = None

    @property
    def breakpoints(self) -> tuple:
        """(S1, S2, S3, S4) along the line: the entry's start, the body's start and end, the
        exit's end (-inf, -inf when the run starts in the body; inf, inf when it never
        ends)."""
        if self.start_m is None:
            return (-math.inf, -math.inf, math.inf, math.inf)
        s2 = self.start_m + self.entry_m
        s3 = s2 + self.length_m
        return (self.start_m, s2, s3, s3 + self.exit_m)

    def fill(self, par: np.ndarray) -> None:
        """The kernel's curve slots of ``par`` (``kernels.curving``); P_CURVE_GN0 is the
        assembly's, from the car's frame at t = 0."""
        par[L.P_CURVE_ON] = 1.0
        par[L.P_CURVE_KAPPA] = -self.outward / self.radius_m
        par[L.P_CURVE_ROLL] = self.outward * self.theta
        par[L.P_CURVE_S1:L.P_CURVE_S4 + 1] = self.breakpoints
        par[L.P_CURVE_HALF_BASE] = 0.5 * CANT_BASE_M
        par[L.P_GRAVITY] = GRAVITY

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

    def info(self, speed: float, centre_behind: float = 0.0) -> dict:
        """What a run's info says of the curve (SI, the speeds also in km/h); with a start,
        the times [s] at which the car's centre (``centre_behind`` the front wheelset)
        passes the breakpoints: ``transitions_s``, the entry's and the exit's (start, end)."""
        out = {"radius_m": self.radius_m, "cant_m": self.cant_m, "hand": self.hand,
               "cant_angle_rad": self.theta,
               "balance_speed_kmh": self.balance_speed * 3.6,
               "cant_deficiency_m": self.cant_deficiency(speed),
               "lateral_acceleration_m_s2": self.lateral_acceleration(speed)}
        if self.start_m is not None:
            t = [float((s + centre_behind) / speed) for s in self.breakpoints]
            out.update(start_m=self.start_m, length_m=self.length_m,
                       entry_transition_m=self.entry_m, exit_transition_m=self.exit_m,
                       transitions_s=[[t[0], t[1]]] + ([[t[2], t[3]]] if math.isfinite(t[2])
                                                        else []))
        return out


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
                         "the contact tables are computed for a wheelset without yaw, which "
                         "a smaller radius's angle of attack would not leave small "
                         "(docs/track.md)")
    cant = spec.get("cant", 0.0)
    if not finite_number(cant) or not 0.0 <= cant <= MAX_CANT_M:
        raise InputError(f"track.curve.cant must be 0 to {MAX_CANT_M:g} m (over "
                         f"{CANT_BASE_M:g} m), got {cant!r}")
    hand = spec.get("hand", "right")
    if hand not in HANDS:
        raise InputError(f"track.curve.hand must be left or right, got {hand!r}")
    start, length, entry, exit_, rounding = (spec.get(k) for k in CURVE_KEYS[3:])
    if rounding is not None and not (finite_number(rounding) and rounding >= 0):
        raise InputError(f"track.curve.rounding must be a length in m, at least 0, got "
                         f"{rounding!r}")
    length = math.inf if length is None else length
    entry = 0.0 if entry is None else entry
    exit_ = 0.0 if exit_ is None else exit_
    for key, val in (("length", length), ("entry_transition", entry),
                     ("exit_transition", exit_)):
        if not (finite_number(val) or (key == "length" and val == math.inf)) or val < 0:
            raise InputError(f"track.curve.{key} must be a length in m, at least 0, got {val!r}")
    if start is None:
        if entry or exit_ or math.isfinite(length) or rounding is not None:
            raise InputError("track.curve: a curve with transitions or a length needs `start`, "
                             "where its entry transition begins along the line [m] (without "
                             "it the run is in the curve's body from its start)")
        return Curve(radius_m=float(r), cant_m=float(cant), hand=str(hand))
    if not finite_number(start) or start < 0:
        raise InputError(f"track.curve.start must be a distance along the line in m, at least 0 "
                         f"(the run starts on the straight before the curve, its front "
                         f"wheelset at 0), got {start!r}")
    if not entry > 0 or (math.isfinite(length) and not exit_ > 0):
        raise InputError("track.curve: a curve entered or left during the run needs its "
                         "transitions (entry_transition, and exit_transition with a length, "
                         "> 0 m): a curvature or cant that steps is no track")
    return Curve(radius_m=float(r), cant_m=float(cant), hand=str(hand), start_m=float(start),
                 length_m=float(length), entry_m=float(entry), exit_m=float(exit_),
                 rounding_m=None if rounding is None else float(rounding))
