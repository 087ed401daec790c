"""Track irregularity in space (MODEL section 3): synthesis from a spectrum, or a file.

Spectra are one-sided PSDs S(f) [m^2/(1/m)] of the spatial frequency f [1/m] (cycles per
metre), so that the variance is the integral of S over f.

* ``paper-lateral`` / ``paper-vertical``: the paper's S(f) = A / f^3 with A = 1e-9 m^3 lateral
  and 2e-9 m^3 vertical (section 6(2)).
* ``ore-{low,high}-{alignment,vertical,cross-level}``: the ORE B176 spectra of German track
  (ORE B176, RP1, 1989), in the form quoted throughout the vehicle-dynamics literature, in
  angular frequency W [rad/m]:
      alignment, vertical: S(W) = A W_c^2 / ((W^2 + W_r^2)(W^2 + W_c^2))  [m^2/(rad/m)]
      cross level:         S(W) = (A_v / b^2) W_c^2 W^2 / ((W^2 + W_r^2)(W^2 + W_c^2)(W^2 + W_s^2))
  with W_c = 0.8246, W_r = 0.0206, W_s = 0.4380 rad/m, b = 0.75 m, and A_a = 2.119e-7 (low),
  6.125e-7 (high), A_v = 4.032e-7 (low), 1.080e-6 (high) m rad. The cross-level spectrum is
  that of the angle (height difference / 2b); we return the height difference z_left - z_right.
  Converted to f: S_f(f) = 2 pi S_W(2 pi f).

Synthesis: a sum of cosines on the FFT grid of the record length, amplitudes sqrt(2 S(f) df),
phases uniform from a seeded generator, zero outside the band; the slope d/dx is synthesised
from the same coefficients, so it is exact.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from derail.errors import InputError, require_positive
from derail.kernels import layout

ORE = {"W_c": 0.8246, "W_r": 0.0206, "W_s": 0.4380, "b": 0.75,
       "A_a": {"low": 2.119e-7, "high": 6.125e-7}, "A_v": {"low": 4.032e-7, "high": 1.080e-6}}
PAPER_A = {"lateral": 1e-9, "vertical": 2e-9}

SPECTRA = ("paper-lateral", "paper-vertical", "ore-low-alignment", "ore-high-alignment",
           "ore-low-vertical", "ore-high-vertical", "ore-low-cross-level",
           "ore-high-cross-level")


def target_psd(name: str, f) -> np.ndarray:
    """One-sided PSD [m^2/(1/m)] of spectrum ``name`` at spatial frequencies f [1/m]."""
    f = np.asarray(f, dtype=float)
    if not isinstance(name, str):
        raise InputError(f"an irregularity spectrum (irregularity.lateral, .vertical, "
                         f".cross_level) is a name, one of {', '.join(SPECTRA)}; got {name!r}")
    if name.startswith("paper-"):
        key = name[len("paper-"):]
        if key not in PAPER_A:
            raise InputError(f"unknown spectrum {name!r}; expected one of {', '.join(SPECTRA)}")
        with np.errstate(divide="ignore"):
            return np.where(f > 0, PAPER_A[key] / np.where(f > 0, f, 1.0) ** 3, 0.0)
    parts = name.split("-", 2)
    if len(parts) != 3 or parts[0] != "ore" or parts[1] not in ("low", "high"):
        raise InputError(f"unknown spectrum {name!r}; expected one of {', '.join(SPECTRA)}")
    level, kind = parts[1], parts[2]
    w = 2 * math.pi * f
    wc, wr, ws = ORE["W_c"], ORE["W_r"], ORE["W_s"]
    if kind == "alignment":
        s = ORE["A_a"][level] * wc**2 / ((w**2 + wr**2) * (w**2 + wc**2))
    elif kind == "vertical":
        s = ORE["A_v"][level] * wc**2 / ((w**2 + wr**2) * (w**2 + wc**2))
    elif kind == "cross-level":
        s_angle = (ORE["A_v"][level] / ORE["b"] ** 2 * wc**2 * w**2
                   / ((w**2 + wr**2) * (w**2 + wc**2) * (w**2 + ws**2)))
        s = s_angle * (2 * ORE["b"]) ** 2  # height difference z_left - z_right
    else:
        raise InputError(f"unknown spectrum {name!r}; expected one of {', '.join(SPECTRA)}")
    return 2 * math.pi * s


def synthesize(name: str, length: float, dx: float = 0.05,
               band: tuple[float, float] = (2.0, 100.0), seed: int = 0):
    """A random irregularity of spectrum ``name`` over ``length`` [m] sampled every ``dx``,
    with wavelengths from band[0] to band[1] [m]. Returns (x, value, slope)."""
    require_positive("length", length, "m")
    require_positive("dx", dx, "m")
    lo, hi = band
    if not (0 < lo < hi):
        raise InputError(f"wavelength band must satisfy 0 < min < max, got {band}")
    if lo < 4 * dx:
        raise InputError(f"shortest wavelength {lo} m needs dx <= {lo / 4:g} m (got {dx} m)")
    n = int(round(length / dx))
    if n < 16:
        raise InputError(f"length {length} m holds fewer than 16 samples at dx = {dx} m")
    n += n % 2
    f = np.fft.rfftfreq(n, dx)
    df = f[1]
    amp = np.sqrt(2.0 * target_psd(name, f) * df)
    amp[(f < 1.0 / hi) | (f > 1.0 / lo) | (f == 0)] = 0.0
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2 * math.pi, f.size)
    coef = 0.5 * n * amp * np.exp(1j * phase)
    value = np.fft.irfft(coef, n)
    slope = np.fft.irfft(1j * 2 * math.pi * f * coef, n)
    x = dx * np.arange(n)
    return x, value, slope


SPACE_ROWS = layout.SPACE_ROWS


@dataclasses.dataclass
class Irregularity:
    """Static track irregularity sampled at x0 + k dx [m]: lateral alignment (left is +y)
    and vertical profile of each rail, with slopes d/dx."""

    dx: float
    lateral: np.ndarray
    vertical_left: np.ndarray
    vertical_right: np.ndarray
    lateral_slope: np.ndarray | None = None
    vertical_left_slope: np.ndarray | None = None
    vertical_right_slope: np.ndarray | None = None
    x0: float = 0.0
    meta: dict = dataclasses.field(default_factory=dict)

    @property
    def x(self) -> np.ndarray:
        """The positions along the track of the samples [m]."""
        return self.x0 + self.dx * np.arange(self.lateral.size)

    def _slope(self, v, s):
        return s if s is not None else np.gradient(v, self.dx)

    def space_table(self):
        """``(x0, dx, table[6, m])`` with rows SPACE_ROWS, for kernel interpolation."""
        rows = [self.lateral, self._slope(self.lateral, self.lateral_slope),
                self.vertical_left, self._slope(self.vertical_left, self.vertical_left_slope),
                self.vertical_right,
                self._slope(self.vertical_right, self.vertical_right_slope)]
        return self.x0, self.dx, np.ascontiguousarray(np.stack(rows), dtype=float)


def make_irregularity(length: float, dx: float = 0.05, *, lateral: str | None = None,
                      vertical: str | None = None, cross_level: str | None = None,
                      band: tuple[float, float] = (2.0, 100.0), seed: int = 0) -> Irregularity:
    """Synthesise alignment, vertical profile and cross level (independent seeds derived from
    ``seed``). The rails' vertical profiles are z = vertical +- cross_level / 2."""
    n = None
    out = {}
    for k, (key, name) in enumerate((("lateral", lateral), ("vertical", vertical),
                                     ("cross", cross_level))):
        if name is None:
            continue
        x, v, s = synthesize(name, length, dx, band, seed=seed * 3 + k)
        out[key] = (v, s)
        n = x.size
    if n is None:
        raise InputError("give at least one of lateral, vertical, cross_level spectra")
    zero = (np.zeros(n), np.zeros(n))
    lat, ver, cro = (out.get("lateral", zero), out.get("vertical", zero),
                     out.get("cross", zero))
    return Irregularity(dx, lat[0], ver[0] + 0.5 * cro[0], ver[0] - 0.5 * cro[0], lat[1],
                        ver[1] + 0.5 * cro[1], ver[1] - 0.5 * cro[1],
                        meta={"lateral": lateral or "", "vertical": vertical or "",
                              "cross_level": cross_level or "", "band_m": list(band),
                              "seed": seed})


def read_irregularity_csv(path, dx: float | None = None) -> Irregularity:
    """CSV with header ``x_m,lateral_m,vertical_left_m,vertical_right_m``, x increasing;
    resampled to a uniform grid (``dx``, default the median spacing)."""
    path = Path(path)
    where = str(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise InputError(f"cannot read irregularity file: {exc.strerror}", path=where) from None
    body = [(k + 1, ln) for k, ln in enumerate(lines) if ln.strip() and not ln.startswith("#")]
    want = ["x_m", "lateral_m", "vertical_left_m", "vertical_right_m"]
    if not body or [c.strip() for c in body[0][1].split(",")] != want:
        raise InputError(f"header must be {','.join(want)}", path=where,
                         line=body[0][0] if body else None)
    rows = []
    for no, ln in body[1:]:
        try:
            vals = [float(v) for v in ln.split(",")]
        except ValueError:
            raise InputError(f"not a number in {ln.strip()!r}", path=where, line=no) from None
        if len(vals) != 4 or not all(math.isfinite(v) for v in vals):
            raise InputError("expected four finite numbers", path=where, line=no)
        if rows and vals[0] <= rows[-1][0]:
            raise InputError("x must increase", path=where, line=no)
        rows.append(vals)
    if len(rows) < 4:
        raise InputError("at least 4 points needed", path=where)
    a = np.asarray(rows)
    step = float(np.median(np.diff(a[:, 0]))) if dx is None else require_positive("dx", dx, "m")
    x = np.arange(a[0, 0], a[-1, 0] + 1e-9, step)
    return Irregularity(step, *(np.interp(x, a[:, 0], a[:, k]) for k in (1, 2, 3)),
                        x0=float(a[0, 0]), meta={"source": where})
