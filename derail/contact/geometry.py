"""Wheel/rail contact geometry tables, computed in advance (MODEL section 4; paper Eq. 1, 2).

Frame: the left wheel on the left rail seen from behind (profiles' convention, ``profiles.py``):
y outward, z up, metres. ``y_wr`` is the wheel's lateral displacement relative to its rail,
outward positive (toward flange contact); the right wheel uses the same tables mirrored.

For each ``y_wr`` of a uniform grid the wheel profile, shifted by y_wr, is lowered onto the
(inclined) rail: the vertical gap's local minima are the contact candidates. The wheel profile is
split at ``y_split`` (the middle of the rigid contact jump with the largest rise of contact
angle, in wheel coordinates; see ``_split_point``) into a tread part and a flange part; the best
candidate of each part gives the tread branch T and the flange branch F. For S1002 the flange
part is the 70 deg flank and the tip; the flange root belongs to the tread branch.
Per branch and grid point the tables hold

    delta_r [m]  rolling-radius increment, R = r0 + delta_r (> 0 toward the flange)
    gamma [rad]  contact angle: slope of the rail at the contact point (> 0 rising outward)
    y_cr, z_cr   contact point on the rail, rail frame [m]
    y_cw, z_cw   contact point on the wheel, wheel frame (y = 0 taping line) [m]
    k_wheel, k_rail  transverse curvatures [1/m], convex positive, concave negative
    height [m]   rigid contact height H: rise of the wheel above its centred position needed
                 to touch on this branch at this y_wr
    ka, kb, kd   Hertz shape factors (a = ka N^1/3, b = kb N^1/3, approach = kd N^2/3)
    valid        1 where the branch has a true local minimum of the gap, else 0

and the table as a whole: ``y_jump`` (where the flange branch takes over in rigid geometry,
H_F = H_T), ``y_tip`` (maximum of the rigid H: flange tip over the rail crown, the direct
derailment threshold), ``b_contact`` (half lateral distance of the centred contact points) and
the largest flange contact angle (for Nadal's limit).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path

import numpy as np

from derail import __version__
from derail.contact.hertz import contact_modulus, shape_factors
from derail.contact.materials import STEEL
from derail.contact.profiles import load_profile
from derail.errors import InputError, require_nonnegative, require_positive
from derail.kernels import layout
from derail.provenance import digest

TABLE_VERSION = 1
BRANCHES = layout.BRANCH_NAMES
FIELDS = layout.FIELD_NAMES
FIELD_UNITS = dict(zip(layout.FIELD_NAMES, layout.FIELD_UNITS, strict=True))


@dataclasses.dataclass(frozen=True)
class TrackSetup:
    """Inputs of a table. Lengths in m; ``inclination`` is the rail cant as a slope (1:40 =
    0.025), applied to rails that are not ``inclined`` already. ``wheel`` and ``rail`` have
    no default: a table is always of a named pair (``derail.run.assembly.track_setup`` gives
    the default car's)."""

    wheel: str
    rail: str
    inclination: float = 0.025
    gauge: float = 1.435
    back_to_back: float = 1.360
    wheel_radius: float = 0.46
    youngs_modulus: float = STEEL.youngs_modulus
    poisson: float = STEEL.poisson
    step: float = 2e-5
    y_min: float = -0.015
    flange_back: float | None = None  # override of the wheel's flange-back y [m]

    def validated(self) -> TrackSetup:
        """These settings checked (an InputError names the one out of range); returns them."""
        require_nonnegative("inclination", self.inclination, "(a slope, 0.025 for 1:40)")
        if self.inclination > 0.2:
            raise InputError(f"inclination is a slope (0.025 for 1:40), got {self.inclination}")
        require_positive("gauge", self.gauge, "m")
        require_positive("back-to-back", self.back_to_back, "m")
        if not 0.5 < self.gauge < 2.0:
            raise InputError(f"gauge is in metres (1.435 for standard gauge), got {self.gauge}")
        if not 0.8 * self.gauge < self.back_to_back < self.gauge:
            raise InputError(f"back-to-back distance {self.back_to_back} m does not fit the "
                             f"gauge {self.gauge} m (expected a little less than the gauge)")
        require_positive("wheel radius", self.wheel_radius, "m")
        if not 0.2 < self.wheel_radius < 1.0:
            raise InputError(f"wheel radius is in metres (0.43 to 0.46), got {self.wheel_radius}")
        require_positive("Young's modulus", self.youngs_modulus, "Pa")
        if not 0.0 <= self.poisson < 0.5:
            raise InputError(f"Poisson's ratio must be in [0, 0.5), got {self.poisson}")
        require_positive("table step", self.step, "m")
        if not 1e-6 <= self.step <= 5e-4:
            raise InputError(f"table step must be between 0.001 and 0.5 mm, got {self.step} m")
        if not -0.05 <= self.y_min < 0.0:
            raise InputError(f"y_min must be between -50 mm and 0, got {self.y_min} m")
        return self


@dataclasses.dataclass
class ContactTables:
    setup: dict
    y_wr: np.ndarray
    branches: dict  # branch -> field -> array
    y_jump: float
    y_tip: float
    y_split: float
    b_contact: float
    flange_angle: float
    height_tip: float
    meta: dict

    @property
    def step(self) -> float:
        """The tables' step in the wheel/rail displacement [m]."""
        return float(self.y_wr[1] - self.y_wr[0])

    def rigid(self, field: str) -> np.ndarray:
        """Field of the branch that carries the wheel in rigid geometry (larger H)."""
        t, f = self.branches["tread"], self.branches["flange"]
        use_f = (f["valid"] > 0) & ((t["valid"] == 0) | (f["height"] > t["height"]))
        return np.where(use_f, f[field], t[field])

    def interp(self, branch: str, field: str, y):
        """``field`` of ``branch`` (tread or flange) at wheel/rail displacements ``y`` [m]."""
        return np.interp(y, self.y_wr, self.branches[branch][field])

    def rolling_radius_difference(self, y_w):
        """Delta r = R_left - R_right [m] of a wheelset displaced laterally by y_w to the left,
        rails fixed, roll neglected (left wheel at y_wr = +y_w, right at -y_w)."""
        dr = self.rigid("delta_r")
        return np.interp(y_w, self.y_wr, dr) - np.interp(-np.asarray(y_w), self.y_wr, dr)

    def equivalent_conicity(self, amplitude: float, n: int = 720) -> float:
        """Equivalent conicity for a sinusoidal lateral motion of the given amplitude [m]
        (harmonic linearisation: the first Fourier coefficient of Delta r / 2)."""
        amplitude = require_positive("amplitude", amplitude, "m")
        if amplitude > min(-self.y_wr[0], self.y_jump + 0.01):
            raise InputError(f"amplitude {amplitude * 1e3:g} mm is outside the table "
                             f"({self.y_wr[0] * 1e3:g} mm to the flange)")
        th = (np.arange(n) + 0.5) * (2.0 * np.pi / n)
        y = amplitude * np.sin(th)
        half = 0.5 * self.rolling_radius_difference(y)
        return float(np.sum(half * np.sin(th)) * (2.0 / n) / amplitude)

    def kernel_array(self) -> np.ndarray:
        """All branch fields as one C-contiguous float64 array [branch, field, y_wr] (the
        order of BRANCHES and FIELDS) for O(1) look-up in kernels."""
        return np.ascontiguousarray(np.stack([
            np.stack([self.branches[b][f] for f in FIELDS]) for b in BRANCHES]), dtype=float)

    def summary(self) -> dict:
        """The tables' landmarks: flange take-over, tip over the crown, split, arm, angle [m,
        rad]."""
        return {
            "y_jump_m": self.y_jump, "y_tip_m": self.y_tip, "y_split_m": self.y_split,
            "b_contact_m": self.b_contact, "flange_angle_rad": self.flange_angle,
            "height_tip_m": self.height_tip,
        }

    # ---------------------------------------------------------------- HDF5 and CSV
    def to_hdf5(self, path) -> None:
        """The tables into ``path`` (HDF5), whole or not at all."""
        from derail.io import atomic_hdf5, hdf5_axis

        with atomic_hdf5(path) as h:
            h.attrs["format"] = "derail contact geometry tables"
            h.attrs["table_version"] = TABLE_VERSION
            h.attrs["derail_version"] = __version__
            h.attrs["setup"] = json.dumps(self.setup)
            h.attrs["meta"] = json.dumps(self.meta)
            for k, v in self.summary().items():
                h.attrs[k] = v
            h.attrs["content_digest"] = self.content_digest()
            hdf5_axis(h, "y_wr", self.y_wr, "m", "wheel/rail lateral displacement (outward +)")
            for b in BRANCHES:
                g = h.create_group(b)
                y = hdf5_axis(g, "y_wr", self.y_wr, "m",  # the group's own axis
                              "wheel/rail lateral displacement (outward +)")
                for f in FIELDS:
                    d = g.create_dataset(f, data=self.branches[b][f], compression="gzip")
                    d.attrs["units"] = FIELD_UNITS[f]
                    d.attrs["long_name"] = f"{b} contact: {f}"
                    d.dims[0].attach_scale(y)

    @classmethod
    def from_hdf5(cls, path) -> ContactTables:
        """Tables back from ``path``; an InputError if of another table version."""
        import h5py

        with h5py.File(path, "r") as h:
            if h.attrs.get("table_version") != TABLE_VERSION:
                raise InputError("not a derail geometry table of this version", path=str(path))
            branches = {b: {f: h[b][f][()] for f in FIELDS} for b in BRANCHES}
            t = cls(setup=json.loads(h.attrs["setup"]), y_wr=h["y_wr"][()],
                    branches=branches, y_jump=float(h.attrs["y_jump_m"]),
                    y_tip=float(h.attrs["y_tip_m"]), y_split=float(h.attrs["y_split_m"]),
                    b_contact=float(h.attrs["b_contact_m"]),
                    flange_angle=float(h.attrs["flange_angle_rad"]),
                    height_tip=float(h.attrs["height_tip_m"]),
                    meta=json.loads(h.attrs["meta"]))
            if h.attrs.get("content_digest") != t.content_digest():
                raise InputError("geometry tables whose contents do not match their stored "
                                 "digest (edited or damaged)", path=str(path))
            return t

    def content_digest(self) -> str:
        """A digest of every number of the tables and of their setup: a table file whose
        contents were changed after it was written does not match it."""
        parts = [json.dumps(self.setup, sort_keys=True), self.y_wr.tobytes()]
        parts += [np.ascontiguousarray(self.branches[b][f], dtype=float).tobytes()
                  for b in BRANCHES for f in FIELDS]
        parts += [repr(float(v)).encode() for v in (self.y_jump, self.y_tip, self.y_split,
                                                     self.b_contact, self.flange_angle,
                                                     self.height_tip)]
        return digest(*parts)

    def to_csv(self, path) -> None:
        """One row per y_wr; columns y_wr and BRANCH_FIELD, SI units in the header."""
        cols = ["y_wr[m]"] + [f"{b}_{f}[{FIELD_UNITS[f]}]" for b in BRANCHES for f in FIELDS]
        data = np.column_stack([self.y_wr] + [self.branches[b][f] for b in BRANCHES
                                              for f in FIELDS])
        from derail.io import write_csv

        write_csv(path, None, data, fmt="%.9e", comments=(
            f"derail contact geometry tables; y_jump = {self.y_jump:.6e} m; y_tip = "
            f"{self.y_tip:.6e} m", ",".join(cols)))


# -------------------------------------------------------------------- building the tables
def _monotone_run(y, z, keep_index):
    """The longest stretch of strictly increasing y containing ``keep_index``."""
    inc = np.diff(y) > 0
    lo = keep_index
    while lo > 0 and inc[lo - 1]:
        lo -= 1
    hi = keep_index
    while hi < len(y) - 1 and inc[hi]:
        hi += 1
    return y[lo:hi + 1], z[lo:hi + 1]


def _spline(y, z):
    from scipy.interpolate import CubicSpline  # only to compute tables, not to read them

    return CubicSpline(y, z, bc_type="natural", extrapolate=False)


def _refine(d, i):
    """Parabolic refinement of a discrete maximum at i: (offset in steps, value)."""
    dm, d0, dp = d[i - 1], d[i], d[i + 1]
    den = dm - 2.0 * d0 + dp
    off = np.where(den < 0.0, 0.5 * (dm - dp) / np.where(den < 0.0, den, -1.0), 0.0)
    off = np.clip(off, -0.5, 0.5)
    return off, d0 - 0.25 * (dm - dp) * off


def _curvature(sp, x, sign):
    d1 = sp(x, 1)
    d2 = sp(x, 2)
    return sign * d2 / (1.0 + d1 * d1) ** 1.5, d1


def _split_point(u_global, y_wr, sp_w, u_tip):
    """Wheel coordinate that separates the tread branch from the flange branch.

    The rigid contact point on the wheel jumps where the gap has two minima of equal depth.
    Runs of consecutive jumps (> 0.5 mm, outward of the centred position) are one event; the
    event with the largest rise of the wheel slope angle is the take-over by the flange (for
    S1002 on UIC60 1:40 it lands on the 70 deg flank; jumps within the tread or onto the flange
    root rise less). The split is the middle of that event's largest single jump. Without any
    jump (conformal, worn pairs) the split is where the wheel slope passes 35 deg.
    """
    du = -np.diff(u_global)  # toward the flange u falls
    centre = int(np.argmin(np.abs(y_wr)))
    cand = [n for n in np.flatnonzero(du > 5e-4) if n >= centre]
    groups: list[list[int]] = []
    for n in cand:
        if groups and n == groups[-1][-1] + 1:
            groups[-1].append(n)
        else:
            groups.append([n])

    def angle(u):
        return float(np.degrees(np.arctan(np.abs(sp_w(u, 1)))))

    best, rise = None, -np.inf
    for g in groups:
        r = angle(u_global[g[-1] + 1]) - angle(u_global[g[0]])
        if r > rise:
            best, rise = g, r
    if best is not None and rise > 5.0:
        n = max(best, key=lambda k: du[k])
        return float(0.5 * (u_global[n] + u_global[n + 1]))
    uu = np.linspace(u_tip, 0.0, 2000)
    ang = np.degrees(np.arctan(np.abs(sp_w(uu, 1))))
    return float(uu[np.flatnonzero(ang < 35.0)[0]])


def _placed_rail(setup, rail):
    """The rail profile inclined (counter-clockwise in the left-rail frame: the head leans
    toward the track centre), its spline, head top and gauge point."""
    yr, zr = rail.y.copy(), rail.z.copy()
    if not rail.inclined and setup.inclination > 0.0:
        th = math.atan(setup.inclination)
        c, s = math.cos(th), math.sin(th)
        yr, zr = c * yr - s * zr, s * yr + c * zr
    itop = int(np.argmax(zr))
    yr, zr = _monotone_run(yr, zr, itop)
    sp_r = _spline(yr, zr)
    # head top: the spline's maximum (not the nearest sample)
    yy = np.linspace(yr[max(np.argmax(zr) - 2, 0)], yr[min(np.argmax(zr) + 2, len(yr) - 1)], 2001)
    zz = sp_r(yy)
    y_top = float(yy[np.nanargmax(zz)])
    z_top = float(np.nanmax(zz))
    inner = yr <= y_top
    depth = z_top - rail.gauge_depth
    if zr[inner].min() > depth:
        raise InputError(f"rail profile does not reach the gauge point {rail.gauge_depth * 1e3:g}"
                         " mm below the head top", path=rail.source)
    # innermost point at gauge depth: the first crossing from the inner end upward
    yi, zi = yr[inner], zr[inner]
    k = int(np.flatnonzero(zi >= depth)[0])
    y_gauge = float(yi[k - 1] + (depth - zi[k - 1]) * (yi[k] - yi[k - 1]) / (zi[k] - zi[k - 1]))
    return yr, sp_r, y_top, y_gauge


def _contact_points(setup, yr, sp_r, sp_w, y_wr, y_off, u_tip):
    """Rigid contact search on aligned grids: per branch (tread/flange split on the wheel) the
    contact point on rail and wheel, the largest gap closure and its validity; and the split."""
    h = setup.step
    n_tab = y_wr.size
    # spatial grids aligned so that wheel index j meets rail index i at y_wr index n: j = i + n
    # rail point i: Yr[i] = yr0 + i h; wheel point j: u[j] = Yr[i] - y_off - y_wr[n]
    yr0 = yr[0]
    n_r = int((yr[-1] - yr0) / h)
    Yr = yr0 + h * np.arange(n_r + 1)
    Zr = sp_r(Yr)
    u0 = yr0 - y_off - y_wr[-1]
    n_w = n_r + n_tab
    U = u0 + h * np.arange(n_w + 1)
    Zw = sp_w(U)  # NaN outside the wheel profile
    Zw = np.where(np.isnan(Zw), np.inf, Zw)
    Zr = np.where(np.isnan(Zr), -np.inf, Zr)

    def gap_max(n, umask_fn=None):
        # d[i] = Zr[i] - Zw[i + shift], shift so that U[j] = Yr[i] - y_off - y_wr[n]
        shift = n_tab - 1 - n
        zw = Zw[shift:shift + n_r + 1]
        d = Zr - zw
        if umask_fn is not None:
            d = np.where(umask_fn(U[shift:shift + n_r + 1]), d, -np.inf)
        return d

    # pass 1: global contact, to find the split between tread and flange on the wheel
    u_global = np.empty(n_tab)
    for n in range(n_tab):
        d = gap_max(n)
        i = int(np.argmax(d))
        u_global[n] = Yr[i] - y_off - y_wr[n]
    y_split = _split_point(u_global, y_wr, sp_w, u_tip)
    out = {}
    for b in BRANCHES:
        mask = (lambda u: u > y_split) if b == "tread" else (lambda u: u <= y_split)
        idx = np.zeros(n_tab, dtype=int)
        dmax = np.full(n_tab, -np.inf)
        off = np.zeros(n_tab)
        valid = np.zeros(n_tab)
        for n in range(n_tab):
            d = gap_max(n, mask)
            i = int(np.argmax(d))
            if not np.isfinite(d[i]) or i == 0 or i == n_r:
                continue
            if not (np.isfinite(d[i - 1]) and np.isfinite(d[i + 1])):
                continue
            o, v = _refine(d, i)
            idx[n], off[n], dmax[n] = i, o, v
            valid[n] = 1.0 if (d[i] >= d[i - 1] and d[i] >= d[i + 1]) else 0.0
        y_cr = Yr[idx] + off * h
        y_cw = y_cr - y_off - y_wr
        ok = valid > 0
        out[b] = {"y_cr": y_cr, "y_cw": y_cw, "dmax": dmax, "valid": valid, "ok": ok}
    return out, y_split


def _branch_fields(setup, out, sp_r, sp_w, centre):
    """Every table field of both branches from the contact points: curvatures, contact angle,
    radius difference, rigid height over the centred tread, Hertz shape factors."""
    t = out["tread"]
    if not t["ok"][centre]:
        raise InputError("no tread contact in the centred position: check gauge, back-to-back "
                         "distance and profiles")
    n_tab = t["ok"].size
    h0 = t["dmax"][centre]
    r0 = setup.wheel_radius
    e_star = contact_modulus(setup.youngs_modulus, setup.poisson)
    branches = {}
    clamped_count = {}
    for b in BRANCHES:
        o = out[b]
        ok = o["ok"]
        # fill invalid entries from the nearest valid one (kept flagged by valid = 0)
        good = np.flatnonzero(ok)
        if good.size == 0:
            raise InputError(f"no {b} contact found anywhere in the table")
        near = good[np.clip(np.searchsorted(good, np.arange(n_tab)), 0, good.size - 1)]
        fill = np.where(ok, np.arange(n_tab), near)
        y_cr = o["y_cr"][fill]
        y_cw = o["y_cw"][fill]
        kr, sr = _curvature(sp_r, y_cr, -1.0)
        kw, sw = _curvature(sp_w, y_cw, +1.0)
        gamma = 0.5 * (np.arctan(sr) + np.arctan(sw))
        z_cw = sp_w(y_cw)
        delta_r = -z_cw
        height = np.where(ok, o["dmax"], o["dmax"][fill]) - h0
        A = 0.5 * np.cos(gamma) / (r0 + delta_r)
        B = 0.5 * (kw + kr)
        ka, kb, kd, clamped = shape_factors(A, B, e_star)
        clamped_count[b] = int(np.count_nonzero(clamped & ok))
        branches[b] = {"delta_r": delta_r, "gamma": gamma, "y_cr": y_cr, "z_cr": sp_r(y_cr),
                       "y_cw": y_cw, "z_cw": z_cw, "k_wheel": kw, "k_rail": kr,
                       "height": height, "ka": ka, "kb": kb, "kd": kd,
                       "valid": o["valid"].astype(float)}
    return branches, clamped_count


def _take_over_and_tip(branches, y_wr, h):
    """Flange take-over y_J (where the flange's rigid height passes the tread's), the flange
    tip over the crown y_tip (the rigid height's maximum past y_J), the height there and the
    largest flange angle between them."""
    T, F = branches["tread"], branches["flange"]
    n_tab = y_wr.size
    flange_carries = (F["valid"] > 0) & ((T["valid"] == 0) | (F["height"] >= T["height"]))
    take = np.flatnonzero(flange_carries & (y_wr > 0.0))
    if take.size == 0:
        raise InputError("the flange never takes over from the tread inside the table")
    n = int(take[0])
    g0 = F["height"][n - 1] - T["height"][n - 1]
    g1 = F["height"][n] - T["height"][n]
    frac = (-g0) / (g1 - g0) if (g1 != g0 and T["valid"][n] > 0) else 1.0
    y_jump = float(y_wr[n - 1] + h * min(max(frac, 0.0), 1.0))
    rigid_h = np.where(flange_carries, F["height"], T["height"])
    beyond = y_wr > y_jump
    itip = int(np.argmax(np.where(beyond, rigid_h, -np.inf)))
    if itip >= n_tab - 2:
        raise InputError("the table ends before the flange tip passes the rail crown")
    o_t, h_tip = _refine(rigid_h, itip)
    y_tip = float(y_wr[itip] + o_t * h)
    sel = (y_wr >= y_jump) & (y_wr <= y_tip) & (F["valid"] > 0)
    flange_angle = float(F["gamma"][sel].max())
    return y_jump, y_tip, float(h_tip), flange_angle


def build_tables(setup: TrackSetup) -> ContactTables:
    """Compute the tables (no cache; see ``contact_tables``)."""
    setup = setup.validated()
    wheel = load_profile(setup.wheel, "wheel")
    rail = load_profile(setup.rail, "rail")
    yr, sp_r, y_top, y_gauge = _placed_rail(setup, rail)
    flange_back = setup.flange_back if setup.flange_back is not None else wheel.flange_back
    # lateral placement (track y of the left rail origin and wheel taping line)
    rail_origin = setup.gauge / 2.0 - y_gauge
    wheel_origin = setup.back_to_back / 2.0 - flange_back
    y_off = wheel_origin - rail_origin  # wheel taping line in the rail frame, centred
    sp_w = _spline(wheel.y, wheel.z)
    h = setup.step
    # table grid: from y_min to past the flange tip over the crown
    u_tip = float(wheel.y[np.argmin(wheel.z)])
    y_tip_guess = y_top - y_off - u_tip
    y_max = y_tip_guess + 0.008
    n_tab = int(math.ceil((y_max - setup.y_min) / h)) + 1
    y_wr = setup.y_min + h * np.arange(n_tab)
    out, y_split = _contact_points(setup, yr, sp_r, sp_w, y_wr, y_off, u_tip)
    centre = int(np.argmin(np.abs(y_wr)))
    branches, clamped = _branch_fields(setup, out, sp_r, sp_w, centre)
    y_jump, y_tip, h_tip, flange_angle = _take_over_and_tip(branches, y_wr, h)
    b_contact = float(rail_origin + branches["tread"]["y_cr"][centre])
    meta = {"hertz_clamped": clamped, "y_offset_wheel_in_rail_m": y_off,
            "y_gauge_point_m": y_gauge, "y_rail_top_m": y_top,
            "rail_origin_track_y_m": rail_origin, "flange_back_m": flange_back,
            "wheel_source": wheel.source, "rail_source": rail.source,
            "wheel_digest": wheel.digest(), "rail_digest": rail.digest()}
    return ContactTables(setup=dataclasses.asdict(setup), y_wr=y_wr, branches=branches,
                         y_jump=y_jump, y_tip=y_tip, y_split=float(y_split),
                         b_contact=b_contact, flange_angle=flange_angle,
                         height_tip=h_tip, meta=meta)


def cache_dir() -> Path:
    return Path(os.environ.get("DERAIL_CACHE_DIR", Path.home() / ".cache" / "derail"))


def cache_key(setup: TrackSetup) -> str:
    wheel = load_profile(setup.wheel, "wheel")
    rail = load_profile(setup.rail, "rail")
    return digest(json.dumps([TABLE_VERSION, wheel.digest(), rail.digest(),
                              {k: v for k, v in dataclasses.asdict(setup).items()
                               if k not in ("wheel", "rail")}], sort_keys=True), length=24)


def contact_tables(setup: TrackSetup | None = None, *, use_cache: bool = True,
                   **kw) -> ContactTables:
    """The wheel/rail contact geometry tables against the wheelset's lateral displacement.

    Parameters
    ----------
    setup : TrackSetup, optional
        The wheel and rail profiles, gauge, rail inclination, wheel radius; or give its
        fields as keywords (``wheel=``, ``rail=`` are required: the profiles are never
        assumed).
    use_cache : bool
        Read and keep the tables in the cache (``~/.cache/derail`` or DERAIL_CACHE_DIR),
        keyed by every input, the profiles' contents included.

    Returns
    -------
    ContactTables
        Per lateral displacement y_wr [m] the tread and flange branches (rolling radius
        difference, contact angle, ...), the flange angle and height.

    Raises
    ------
    InputError
        A profile that cannot be read or a setting out of range.

    Examples
    --------
    >>> from derail import contact_tables
    >>> t = contact_tables(wheel="shinkansen", rail="jis60", wheel_radius=0.43)
    >>> round(float(t.height_tip) * 1e3)
    30
    """
    if setup is None:
        if "wheel" not in kw or "rail" not in kw:
            raise InputError("contact_tables needs a TrackSetup or wheel= and rail= (the "
                             "profiles are never assumed)")
        setup = TrackSetup(**kw)
    setup = setup.validated()
    if not use_cache:
        return build_tables(setup)
    path = cache_dir() / f"geometry-{cache_key(setup)}.h5"
    if path.exists():
        try:
            return ContactTables.from_hdf5(path)
        except (OSError, KeyError, InputError):
            path.unlink(missing_ok=True)  # stale or damaged cache entry: rebuild
    tables = build_tables(setup)
    try:
        tables.to_hdf5(path)
    except OSError:
        pass  # a read-only cache folder must not stop the computation
    return tables
