"""Rail as the wheel feels it: equivalent springs, mass and damping (MODEL section 10, paper
Eq. 11-16 and 36), after Hoshino's practical solution for the torsion of the rail.

Units SI. The paper's section 6 lists its 60 kg rail track with misprinted units; read as
C [kN m^2], C_w [kN m^4], EI [kN m^2], K_y and D per unit length [kN/m^2] (MODEL section 10).
Shear-centre height above the rail base: h_2r = h_rq - h0 = 0.038 m.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from derail.errors import InputError, finite_number
from derail.kernels.layout import RAIL_PARAM_NAMES

#: c/k of the paper's guard (7.756 kN s/m over 15,000 kN/m): the loss ratio we give the rail
#: springs, for want of published rail damping (MODEL section 10 leaves it open)
PAPER_DAMPING_TIME = 7.756e3 / 15.0e6


@dataclasses.dataclass(frozen=True)
class RailParameters:
    """The track under one wheel. Defaults: the paper's section 6, 60 kg rail track.

    Give ``k_ry``, ``k_rz``, ``c_ry``, ``c_rz`` to override the derived springs and dampers.
    """

    m_r: float = 100.0          # kg, equivalent rail mass moving laterally with the wheel
    h_rq: float = 0.174         # m, height of the lateral load above the rail base
    b1r: float = 0.138          # m, rail pad width
    b2r: float = 0.103          # m, distance between the fastening clips
    h0: float = 0.136           # m, height of the load point above the shear centre
    k1r: float = 89.0e6         # N/m, rail pad stiffness (per fastening)
    k2r: float = 5.78e6         # N/m, clip stiffness (each)
    a_r: float = 0.6            # m, fastening spacing
    C: float = 230.3e3          # N m^2, torsional rigidity
    Cw: float = 3.26e3          # N m^4, warping rigidity
    D: float = math.inf         # N/m^2, ballast (support) modulus per unit length
    K_y: float = 19.6e6         # N/m^2, lateral fastening stiffness per unit length
    EI_y: float = 1.072e6       # N m^2, lateral bending rigidity of the rail
    EI_z: float = 6.359e6       # N m^2, vertical bending rigidity of the rail
    n: float = 1.7              # weight of neighbouring fastenings (Hoshino)
    damping_time: float = PAPER_DAMPING_TIME  # s, c / k for derived dampers
    contact_damping_ratio: float = 0.1  # wheel vertical contact mode (half a wheelset)
    k_ry: float | None = None   # N/m, override of the lateral spring
    k_rz: float | None = None   # N/m, override of the vertical spring
    c_ry: float | None = None   # N s/m
    c_rz: float | None = None   # N s/m

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if v is None:
                continue
            if not isinstance(v, (int, float)) or math.isnan(v) or v <= 0.0:
                raise InputError(f"rail parameter {f.name} must be a number > 0, got {v!r}")
        if self.h_rq <= self.h0:
            raise InputError(f"rail: h_rq ({self.h_rq} m) must exceed h0 ({self.h0} m): the "
                             "shear centre lies above the rail base")
        if self.a_r * math.sqrt(self.C / self.Cw) <= 1.0:
            raise InputError("rail: a_r sqrt(C/Cw) must exceed 1 for Hoshino's solution")

    @property
    def h2r(self) -> float:
        """Shear-centre height above the rail base [m]."""
        return self.h_rq - self.h0

    def kernel_params(self) -> np.ndarray:
        """The rail's values in the order the kernels read them (RAIL_PARAM_NAMES)."""
        vals = {"h2r": self.h2r}
        return np.array([vals.get(k, getattr(self, k, None)) for k in RAIL_PARAM_NAMES],
                        dtype=float)

    # ---------------------------------------------------------------- springs
    def anti_tilt(self, theta: float = 0.0, rail_seat_load: float = 0.0) -> float:
        """k_f [N m/(rad m)] (Eq. 14; Eq. 15-16 once the pad lifts)."""
        from derail.kernels.trackside import anti_tilt

        return float(anti_tilt(theta, rail_seat_load, self.k1r, self.k2r, self.b1r, self.b2r,
                               self.a_r))

    def torsional_compliance(self, k_f: float | None = None) -> float:
        """d [rad/(N m)] (Eq. 12, made homogeneous: see docs/track.md)."""
        from derail.kernels.trackside import torsional_compliance

        k_f = self.anti_tilt() if k_f is None else k_f
        return float(torsional_compliance(k_f, self.a_r, self.n, self.C, self.Cw, self.h0,
                                          self.h2r, self.K_y, self.EI_y))

    def lateral_stiffness(self, d: float | None = None) -> float:
        """k_ry [N/m] (Eq. 11), or the override."""
        if self.k_ry is not None:
            return self.k_ry
        from derail.kernels.trackside import lateral_rail_stiffness

        d = self.torsional_compliance() if d is None else d
        return float(lateral_rail_stiffness(d, self.h0, self.K_y, self.EI_y))

    def bending_length(self) -> float:
        """1 / beta [m] of the rail's vertical bending on its support (0: a rigid support):
        the length over which the rail rounds a kink in its support's level."""
        if math.isinf(self.D):
            return 0.0
        return float((4.0 * self.EI_z / self.D) ** 0.25)

    def vertical_bending_stiffness(self) -> float:
        """k_rz' [N/m] (Eq. 13): inf for a rigid support (D = inf)."""
        if math.isinf(self.D):
            return math.inf
        beta = (self.D / (4.0 * self.EI_z)) ** 0.25
        zeta = self.a_r * beta / 2.0
        return 8.0 * self.EI_z * beta**3 / (math.exp(-zeta) * (math.cos(zeta) + math.sin(zeta)))

    def vertical_stiffness(self, y_cr: float = 0.0, d: float | None = None) -> float:
        """k_rz [N/m] = k_rz' / (1 + y_cr^2 d k_rz') (Eq. 11 made dimensionless: the twist of
        the rail under a wheel load at y_cr from its centre line), or the override."""
        if self.k_rz is not None:
            return self.k_rz
        d = self.torsional_compliance() if d is None else d
        kp = self.vertical_bending_stiffness()
        if math.isinf(kp):
            return math.inf if y_cr == 0.0 else 1.0 / (y_cr * y_cr * d)
        return kp / (1.0 + y_cr * y_cr * d * kp)

    def lateral_damping(self) -> float:
        """The rail's lateral damping [N s/m]: given, or the damping time times the stiffness."""
        return self.c_ry if self.c_ry is not None else self.damping_time * self.lateral_stiffness()

    def rail_seat_load(self, wheel_load: float) -> float:
        """w1 [N] = P (1 - e^-zeta cos zeta) (Eq. 16b); P itself on a rigid support."""
        if math.isinf(self.D):
            return wheel_load
        zeta = self.a_r * (self.D / (4.0 * self.EI_z)) ** 0.25 / 2.0
        return wheel_load * (1.0 - math.exp(-zeta) * math.cos(zeta))

    def loaded_lateral_stiffness(self, lateral_force: float, wheel_load: float) -> float:
        """k_ry [N/m] under a lateral force at h0 above the shear centre and a wheel load:
        the rail tilts, the pad lifts past theta1, k_f and with it k_ry fall (assumption 7's
        nonlinearity). Equals ``lateral_stiffness()`` while the pad stays in contact.

        Analysis only (``report`` and ``derail rail``): the vehicle runs on the linear k_ry
        of the unlifted pad (docs/track.md says why)."""
        if self.k_ry is not None:
            return self.k_ry
        from derail.kernels.trackside import lateral_rail_stiffness, rail_tilt

        _, d = rail_tilt(abs(lateral_force) * self.h0, self.rail_seat_load(wheel_load),
                         self.kernel_params())
        return float(lateral_rail_stiffness(d, self.h0, self.K_y, self.EI_y))

    def natural_frequencies(self, wheel_mass: float) -> dict:
        """Lateral natural frequencies [Hz]: the rail mass alone on k_ry, and with the wheel's
        share of the wheelset mass moving with it (tread contact)."""
        k = self.lateral_stiffness()
        return {"rail_alone_hz": math.sqrt(k / self.m_r) / (2 * math.pi),
                "with_wheel_hz": math.sqrt(k / (self.m_r + wheel_mass)) / (2 * math.pi)}

    def report(self, wheel_mass: float = 890.0, lateral_force: float = 60e3,
               wheel_load: float = 30e3) -> dict:
        """The derived springs and frequencies, and (analysis only) the lateral spring with
        the pad lifting under ``lateral_force`` and ``wheel_load`` [N]."""
        d = self.torsional_compliance()
        return {"k_f_N": self.anti_tilt(), "d_rad_per_Nm": d,
                "k_ry_N_m": self.lateral_stiffness(d), "c_ry_Ns_m": self.lateral_damping(),
                "k_rz_prime_N_m": self.vertical_bending_stiffness(),
                "k_ry_loaded_N_m": self.loaded_lateral_stiffness(lateral_force, wheel_load),
                "loaded_case_Q_N": lateral_force, "loaded_case_P_N": wheel_load,
                **self.natural_frequencies(wheel_mass)}


#: the paper's 60 kg rail track (section 6)
RAIL_60KG = RailParameters()


@dataclasses.dataclass(frozen=True)
class Guard:
    """Anti-derailment guard on the back of the flange (Eq. 19-20). Off by default."""

    enabled: bool = False
    gap: float = 0.03             # m, u_G: flange-back clearance to the guard
    stiffness: float = 15.0e6     # N/m, k_Gy
    damping: float = 7.756e3      # N s/m, c_Gy
    #: m, its top above the rail top; 0: the paper's, a spring without a top that no wheel
    #: climbs. With a top, a flange tip lifted above it climbs over, and one less deep below
    #: it than its back is past the face rides on it (docs/post-derailment.md)
    height: float = 0.0
    #: m, its width: a flange back pressed past it has crossed it
    width: float = 0.05

    def __post_init__(self):
        for name in ("gap", "stiffness", "damping", "height", "width"):
            v = getattr(self, name)
            if not finite_number(v) or v < 0.0:  # an infinite stiffness diverged the run
                raise InputError(f"guard {name} must be a finite number >= 0, got {v!r}")

    def force(self, y_out: float, ydot_out: float = 0.0) -> float:
        """Q_G [N] on a wheel displaced ``y_out`` outward relative to the track."""
        if not self.enabled:
            return 0.0
        from derail.kernels.trackside import guard_force

        return float(guard_force(y_out, ydot_out, self.gap, self.stiffness, self.damping))


#: the paper's guard (section 6(4)): u_G = 0.03 m, 15,000 kN/m, 7.756 kN s/m
PAPER_GUARD = Guard(enabled=True)
