"""Track motion in time: sine, the paper's artificial wave, recorded ground motion
(MODEL section 3; paper section 6(3)-(4)).

Everything ends as a ``TimeHistory`` (displacement, velocity, acceleration on a uniform time
grid, SI units) and, for the kernels, as one flat array (``time_table``) that
``derail.kernels.trackside.sample_uniform`` interpolates: no Python inside the time loop.

Records: PEER NGA ``.AT2`` (units of g), K-NET / KiK-net ASCII (counts with a scale factor,
gal), and two-column CSV (``time_s`` and ``acc_m_s2``, ``acc_g`` or ``acc_gal``). Processing
(``process_record``): optional time window, then ``integrate``: removal of the mean, an optional
zero-phase Butterworth high-pass (default corner 0.05 Hz), integration from rest and removal of
a quadratic-plus-cubic displacement baseline, so that the track starts at rest and the
displacement does not drift away; then optional scaling to a target peak acceleration or
displacement.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np

from derail.constants import GRAVITY
from derail.errors import InputError, implausible, require_finite, require_positive
from derail.io import read_lines
from derail.kernels import layout

GAL = 0.01   # m/s^2 per gal


@dataclasses.dataclass
class Record:
    """A recorded acceleration on a uniform time grid."""

    acc: np.ndarray  # m/s^2
    dt: float        # s
    name: str
    source: str
    component: str = ""

    @property
    def npts(self) -> int:
        """The number of samples."""
        return int(self.acc.size)

    @property
    def pga(self) -> float:
        """The peak ground acceleration [m/s^2]."""
        return float(np.max(np.abs(self.acc)))


@dataclasses.dataclass
class TimeHistory:
    """Displacement [m], velocity [m/s], acceleration [m/s^2] at t0 + k dt."""

    disp: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    dt: float
    t0: float = 0.0
    name: str = ""
    meta: dict = dataclasses.field(default_factory=dict)

    @property
    def time(self) -> np.ndarray:
        """The sample times [s]."""
        return self.t0 + self.dt * np.arange(self.disp.size)

    @property
    def t_end(self) -> float:
        """The last sample's time [s]."""
        return self.t0 + self.dt * (self.disp.size - 1)

    def summary(self) -> dict:
        """Peaks and sampling: points, dt [s], PGA [m/s^2], PGV [m/s], PGD [m], duration [s]."""
        return {"npts": int(self.disp.size), "dt_s": self.dt,
                "pga_m_s2": float(np.max(np.abs(self.acc))),
                "pgv_m_s": float(np.max(np.abs(self.vel))),
                "pgd_m": float(np.max(np.abs(self.disp))),
                "duration_s": self.dt * (self.disp.size - 1)}

    def scaled(self, factor: float) -> TimeHistory:
        """The history with displacement, velocity and acceleration times ``factor``."""
        return dataclasses.replace(self, disp=self.disp * factor, vel=self.vel * factor,
                                   acc=self.acc * factor, meta={**self.meta, "scale": factor})


# ------------------------------------------------------------------------ analytic inputs
def sine(amplitude: float, frequency: float, duration: float, dt: float = 1e-3,
         t_start: float = 0.0) -> TimeHistory:
    """y = A sin(2 pi f (t - t_start)) for t >= t_start (zero before)."""
    require_positive("frequency", frequency, "Hz")
    require_positive("duration", duration, "s")
    require_positive("dt", dt, "s")
    a = require_finite("amplitude", amplitude, "m")
    require_finite("t_start", t_start, "s")
    t = dt * np.arange(int(round((t_start + duration) / dt)) + 1)
    w = 2 * math.pi * frequency
    tau = np.maximum(t - t_start, 0.0)
    on = t >= t_start
    return TimeHistory(np.where(on, a * np.sin(w * tau), 0.0),
                       np.where(on, a * w * np.cos(w * tau), 0.0),
                       np.where(on, -a * w * w * np.sin(w * tau), 0.0), dt,
                       name=f"sine {frequency:g} Hz", meta={"kind": "sine", "amplitude_m": a,
                                                            "frequency_hz": frequency})


def artificial_wave(amplitude: float, frequency: float, dt: float = 1e-3, t_start: float = 0.0,
                    duration: float | None = None) -> TimeHistory:
    """The paper's artificial wave (section 6(4)): 5 periods of a sine under a half sine whose
    period is 10 fundamental periods,

        y = A sin(w tau) sin(w tau / 10),  w = 2 pi f,  tau = t - t_start in [0, 5/f], else 0.

    The envelope peaks at A after 2.5 periods; |y| peaks at 0.988 A near 2.25 and 2.75 periods
    (where the carrier peaks). ``amplitude`` is this A, the paper's amplitude. Displacement
    and velocity are zero at both ends. ``duration`` (default: the
    wave plus 2 s) sets the length of the record.
    """
    require_positive("frequency", frequency, "Hz")
    require_positive("dt", dt, "s")
    a = require_finite("amplitude", amplitude, "m")
    require_finite("t_start", t_start, "s")
    if duration is None:
        duration = t_start + 5.0 / frequency + 2.0
    require_positive("duration", duration, "s")
    t = dt * np.arange(int(round(duration / dt)) + 1)
    w = 2 * math.pi * frequency
    tau = t - t_start
    on = (tau >= 0.0) & (tau <= 5.0 / frequency)
    s1, c1 = np.sin(w * tau), np.cos(w * tau)
    s2, c2 = np.sin(w * tau / 10), np.cos(w * tau / 10)
    w2 = w / 10
    disp = a * s1 * s2
    vel = a * (w * c1 * s2 + w2 * s1 * c2)
    acc = a * (-(w * w + w2 * w2) * s1 * s2 + 2 * w * w2 * c1 * c2)
    z = np.zeros_like(t)
    return TimeHistory(np.where(on, disp, z), np.where(on, vel, z), np.where(on, acc, z), dt,
                       name=f"artificial wave {frequency:g} Hz",
                       meta={"kind": "artificial", "amplitude_m": a, "frequency_hz": frequency,
                             "t_start_s": t_start})


#: Hz: the shaking frequencies studied for running safety: the paper sweeps 0.5-3.0 Hz, and
#: the ground motion that sways a car on its suspension (body modes 0.5-1.3 Hz) carries its
#: energy below about 5 Hz
USUAL_FREQUENCY_HZ = 5.0
#: g: a peak acceleration of the track beyond any recorded strong motion's (the largest PGA
#: recorded is about 4 g, KiK-net IWTH25 in the 2008 Iwate-Miyagi earthquake; 2.7 g at K-NET
#: MYG004 in 2011; Kobe JMA 0.83 g)
USUAL_PEAK_ACCELERATION_G = 4.0


def wave_plausible(name: str, frequency_hz: float, amplitude_m: float | None = None) -> None:
    """Warn (one line) of a wave beyond the shaking the field studies: a frequency above
    USUAL_FREQUENCY_HZ, or a peak acceleration (2 pi f)^2 A above USUAL_PEAK_ACCELERATION_G."""
    if frequency_hz > USUAL_FREQUENCY_HZ:
        implausible(name, frequency_hz, f"running-safety studies shake at up to "
                    f"{USUAL_FREQUENCY_HZ:g} Hz; the paper at 0.5-3 Hz", "at a higher "
                    "frequency a few centimetres are already several g of shaking")
    if amplitude_m is not None:
        acceleration_plausible(f"the peak acceleration of {name} at {frequency_hz:g} Hz in g",
                               (2 * math.pi * frequency_hz) ** 2 * abs(amplitude_m) / GRAVITY)


def acceleration_plausible(name: str, g: float) -> None:
    """Warn (one line) of a peak acceleration ``g`` [g] beyond any recorded strong motion's;
    ``name`` says what it is of, in g."""
    if g > USUAL_PEAK_ACCELERATION_G:
        implausible(name, g, f"strong motion reaches {USUAL_PEAK_ACCELERATION_G:g} g "
                    "at the most")


#: m/s: seismic waves pass along the ground at about 100 m/s (soft soil, surface waves) to a
#: few km/s (body waves arriving at a slant); slower than this relative to a train is none
SLOWEST_APPARENT_VELOCITY = 50.0


def passage_delays(offsets, velocity, where: str = "excitation.apparent_velocity"):
    """The delay [s] of the shaking under each wheelset when it is a wave passing along the
    track at ``velocity`` [m/s] relative to the train: positive, it reaches the front
    wheelset first and each one behind it later by its distance over the velocity; negative,
    it comes from the rear; None or infinite, every wheelset at once (zeros). ``offsets``
    [m]: each wheelset's distance behind the front one. The scenario's shaking is the motion
    under the wheelset the wave reaches first. A wave of apparent velocity c along the ground
    passes a train running at V against it at c + V relative to the train, with it at c - V."""
    offsets = np.asarray(offsets, dtype=float)
    if velocity is None:
        return np.zeros_like(offsets)
    if (isinstance(velocity, bool) or not isinstance(velocity, (int, float))
            or math.isnan(velocity) or velocity == 0.0):
        raise InputError(f"{where} must be a number of m/s other than 0 (positive: the wave "
                         f"reaches the front wheelset first; inf: uniform), got {velocity!r}")
    if math.isinf(velocity):
        return np.zeros_like(offsets)
    if abs(velocity) < SLOWEST_APPARENT_VELOCITY:
        implausible(where, velocity, f"seismic waves pass at 100 m/s to a few km/s; under "
                    f"{SLOWEST_APPARENT_VELOCITY:g} m/s relative to a train is none")
    ref = offsets[0] if velocity > 0.0 else offsets[-1]
    return (offsets - ref) / velocity


# ------------------------------------------------------------------------ record readers
def _numbers(lines, first_line_no, where):
    vals = []
    for k, line in enumerate(lines):
        for tok in line.replace(",", " ").split():
            try:
                v = float(tok)
            except ValueError:
                raise InputError(f"not a number: {tok!r}", path=where,
                                 line=first_line_no + k) from None
            if not math.isfinite(v):  # "nan" and "inf" read as numbers
                raise InputError(f"not a finite number: {tok!r}", path=where,
                                 line=first_line_no + k)
            vals.append(v)
    return np.asarray(vals)


def read_at2(path) -> Record:
    """PEER NGA .AT2: 4 header lines (the 4th ``NPTS= n, DT= dt SEC``), values in g."""
    path = Path(path)
    where = str(path)
    lines = read_lines(path, "record")
    if len(lines) < 5:
        raise InputError("too short for a PEER AT2 file (4 header lines, then values)",
                         path=where)
    if "G" not in lines[2].upper().split():
        raise InputError(f"expected 'UNITS OF G' on line 3, got {lines[2].strip()!r}",
                         path=where, line=3)
    m = re.search(r"NPTS\s*=\s*([0-9]+)\s*,?\s*DT\s*=\s*([-+0-9.eE]+)", lines[3], re.I)
    if not m:
        raise InputError(f"expected 'NPTS= n, DT= dt SEC' on line 4, got {lines[3].strip()!r}",
                         path=where, line=4)
    npts, dt = int(m.group(1)), float(m.group(2))
    if not (dt > 0.0 and math.isfinite(dt)):
        raise InputError(f"DT must be a finite number > 0 s, got {dt}", path=where, line=4)
    vals = _numbers(lines[4:], 5, where)
    if vals.size < npts:
        raise InputError(f"NPTS = {npts} but only {vals.size} values: truncated file?",
                         path=where, line=len(lines))
    if vals.size > npts:
        raise InputError(f"NPTS = {npts} but {vals.size} values follow", path=where, line=4)
    if not np.all(np.isfinite(vals)):
        k = int(np.flatnonzero(~np.isfinite(vals))[0])
        raise InputError(f"value {k + 1} is not finite", path=where)
    return Record(vals * GRAVITY, dt, name=lines[1].strip(), source=where,
                  component=lines[1].rsplit(",", 1)[-1].strip())


def read_knet(path) -> Record:
    """K-NET / KiK-net ASCII (``Sampling Freq(Hz)``, ``Scale Factor  a(gal)/b``, ``Memo.``
    header, then counts); the mean is removed as the format requires."""
    path = Path(path)
    where = str(path)
    lines = read_lines(path, "record")
    fs = scale = None
    comp = ""
    start = None
    for k, line in enumerate(lines):
        low = line.lower()
        if low.startswith("sampling freq"):
            m = re.search(r"([0-9.]+)\s*hz", low[len("sampling freq(hz)"):])
            if not m:
                raise InputError(f"cannot read the sampling frequency in {line.strip()!r}",
                                 path=where, line=k + 1)
            fs = float(m.group(1))
        elif low.startswith("scale factor"):
            m = re.search(r"([0-9.eE+-]+)\s*\(gal\)\s*/\s*([0-9.eE+-]+)", line)
            if not m:
                raise InputError(f"cannot read the scale factor in {line.strip()!r}",
                                 path=where, line=k + 1)
            scale = float(m.group(1)) / float(m.group(2))
        elif low.startswith("dir."):
            comp = line[4:].strip()
        elif low.startswith("memo"):
            start = k + 1
            break
    if fs is None or scale is None or start is None:
        raise InputError("not a K-NET/KiK-net ASCII file (Sampling Freq, Scale Factor and "
                         "Memo. lines expected)", path=where)
    if not (fs > 0.0 and math.isfinite(fs)):
        raise InputError(f"sampling frequency must be a finite number > 0 Hz, got {fs}",
                         path=where)
    if not (math.isfinite(scale) and scale != 0.0):
        raise InputError(f"the scale factor must be a finite number other than 0, got {scale}",
                         path=where)
    counts = _numbers(lines[start:], start + 1, where)
    if counts.size < 10:
        raise InputError("fewer than 10 samples after the header: truncated file?", path=where)
    acc = (counts * scale - np.mean(counts * scale)) * GAL
    return Record(acc, 1.0 / fs, name=path.stem, source=where, component=comp)


def read_csv_record(path) -> Record:
    """Two columns with a header: ``time_s`` and one of ``acc_m_s2``, ``acc_g``, ``acc_gal``;
    uniform time steps."""
    path = Path(path)
    where = str(path)
    lines = read_lines(path, "record")
    body = [(k + 1, ln) for k, ln in enumerate(lines) if ln.strip() and not ln.startswith("#")]
    if not body:
        raise InputError("empty record file", path=where)
    header_no, header = body[0]
    cols = [c.strip().lower() for c in header.split(",")]
    units = {"acc_m_s2": 1.0, "acc_g": GRAVITY, "acc_gal": GAL}
    if len(cols) != 2 or cols[0] != "time_s" or cols[1] not in units:
        raise InputError(f"header must be 'time_s,acc_m_s2' (or acc_g, acc_gal), got "
                         f"{header.strip()!r}", path=where, line=header_no)
    t, a = [], []
    for no, ln in body[1:]:
        parts = ln.split(",")
        if len(parts) != 2:
            raise InputError(f"expected two values, got {ln.strip()!r}", path=where, line=no)
        try:
            t.append(float(parts[0]))
            a.append(float(parts[1]))
        except ValueError:
            raise InputError(f"not a number in {ln.strip()!r}", path=where, line=no) from None
        if not (math.isfinite(t[-1]) and math.isfinite(a[-1])):
            raise InputError("value is not finite", path=where, line=no)
    if len(t) < 10:
        raise InputError(f"at least 10 samples needed, found {len(t)}", path=where)
    t = np.asarray(t)
    d = np.diff(t)
    dt = float(np.mean(d))
    if not dt > 0.0:
        raise InputError("time must increase (dt > 0)", path=where)
    bad = np.flatnonzero(np.abs(d - dt) > 1e-6 * dt + 1e-9)
    if bad.size:
        raise InputError(f"time step is not uniform at t = {t[bad[0] + 1]:g} s", path=where,
                         line=body[1 + bad[0] + 1][0])
    return Record(np.asarray(a) * units[cols[1]], dt, name=path.stem, source=where)


def bundled_records() -> dict[str, dict]:
    """The records the package ships, {short name: entry} from
    ``data/records/catalogue.toml``; each entry's ``path`` is the file on disk."""
    from derail._data import DATA
    from derail.io import read_toml

    folder = DATA / "records"
    cat = read_toml(folder / "catalogue.toml", "no record catalogue")
    return {name: {**entry, "path": folder / entry["file"]} for name, entry in cat.items()}


def find_record(spec) -> Path:
    """The record file that ``spec`` names: a path that exists, else a bundled record by short
    name (``kobe-ns``), alias (``kobe``) or file name (``RSN1106_KOBE_KJM000.AT2``)."""
    path = Path(spec)
    if path.exists():
        return path
    cat = bundled_records()
    key = str(spec).lower()
    for name, entry in cat.items():
        names = {name, *(a.lower() for a in entry.get("aliases", [])),
                 Path(entry["file"]).name.lower()}
        if key in names:
            return entry["path"]
    raise InputError("no such record file, nor a bundled record of that name (bundled: "
                     + ", ".join(cat) + "; `derail records` lists them)", path=str(spec))


#: the sampling a ground-motion record may have [s]: strong-motion records are sampled at
#: 0.005 to 0.02 s (PEER, K-NET); 0.1 ms resolves 500 Hz at 20 samples a period, 0.1 s only
#: 0.5 Hz. Outside, the file is not a record (or its time column is not in seconds)
RECORD_DT_RANGE = (1e-4, 0.1)


def read_record(path) -> Record:
    """Any supported record, told apart by its content; ``path`` is a file or the name of a
    bundled record (``find_record``); its sampling within RECORD_DT_RANGE."""
    rec = _read_any_record(find_record(path))
    lo, hi = RECORD_DT_RANGE
    if not lo <= rec.dt <= hi:
        raise InputError(f"the record is sampled every {rec.dt:g} s; a ground-motion record "
                         f"is sampled every {lo:g} to {hi:g} s (time in seconds?)",
                         path=str(path))
    return rec


def _read_any_record(path) -> Record:
    """The record of an existing file, by its content."""
    if path.is_dir():
        raise InputError("is a folder, not a record file (give the .AT2, K-NET or CSV file)",
                         path=str(path))
    if not path.is_file():
        raise InputError("is not a regular file (a pipe or a device); give the .AT2, K-NET "
                         "or CSV file", path=str(path))
    try:
        head = path.read_text(errors="replace")[:2000]
    except OSError as exc:
        raise InputError(f"cannot read the record: {exc.strerror}", path=str(path)) from None
    if "PEER" in head.upper().splitlines()[0] if head else False:
        return read_at2(path)
    if path.suffix.upper() == ".AT2" or re.search(r"NPTS\s*=", head, re.I):
        return read_at2(path)
    if re.search(r"^sampling freq", head, re.I | re.M):
        return read_knet(path)
    return read_csv_record(path)


# ------------------------------------------------------------------------ processing
def integrate(acc: np.ndarray, dt: float, highpass_hz: float | None = 0.05,
              order: int = 4) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Baseline-corrected acceleration, velocity and displacement, starting at rest.

    1. remove the mean; 2. if ``highpass_hz``, a zero-phase Butterworth high-pass of ``order``
    on the record padded with zeros (Boore & Bommer 2005); 3. trapezoidal integration from rest;
    4. least-squares removal of c2 t^2 + c3 t^3 from the displacement (and the matching terms
    from velocity and acceleration), which keeps d(0) = v(0) = 0 and takes out the drift.
    """
    from scipy import signal
    from scipy.integrate import cumulative_trapezoid

    a = np.asarray(acc, dtype=float) - float(np.mean(acc))
    if highpass_hz:
        nyq = 0.5 / dt
        if not 0.0 < highpass_hz < nyq:
            raise InputError(f"high-pass corner must be between 0 and {nyq:g} Hz, got "
                             f"{highpass_hz}")
        npad = int(math.ceil(1.5 * order / highpass_hz / dt))
        padded = np.concatenate([np.zeros(npad), a, np.zeros(npad)])
        sos = signal.butter(order, highpass_hz, "highpass", fs=1.0 / dt, output="sos")
        a = signal.sosfiltfilt(sos, padded)[npad:npad + a.size]
    v = cumulative_trapezoid(a, dx=dt, initial=0.0)
    d = cumulative_trapezoid(v, dx=dt, initial=0.0)
    t = dt * np.arange(a.size)
    T = t[-1]
    # c2 t^2 + c3 t^3 with the record's end displacement and velocity: the track ends at rest
    c = np.linalg.solve(np.array([[T * T, T**3], [2 * T, 3 * T * T]]), np.array([d[-1], v[-1]]))
    d = d - (c[0] * t**2 + c[1] * t**3)
    v = v - (2 * c[0] * t + 3 * c[1] * t**2)
    a = a - (2 * c[0] + 6 * c[1] * t)
    return a, v, d


def process_record(record: Record, *, highpass_hz: float | None = 0.05,
                   window: tuple[float, float] | None = None, scale_pga: float | None = None,
                   scale_pgd: float | None = None, factor: float = 1.0) -> TimeHistory:
    """Window, baseline-correct and integrate a record, then scale it.

    ``scale_pga`` [m/s^2] or ``scale_pgd`` [m] scale to a target peak (not both); ``factor``
    multiplies after that (e.g. -1 to flip a direction).
    """
    acc = record.acc
    t0 = 0.0
    if window is not None:
        lo, hi = window
        if not (0.0 <= lo < hi):
            raise InputError(f"time window must satisfy 0 <= start < end, got {window}")
        i0 = int(round(lo / record.dt))
        i1 = min(int(round(hi / record.dt)) + 1, acc.size)
        if i1 - i0 < 10:
            raise InputError(f"time window {window} s holds fewer than 10 samples of "
                             f"{record.source} ({record.npts} samples, dt {record.dt} s)")
        acc = acc[i0:i1]
        t0 = 0.0  # the window starts the clock
    a, v, d = integrate(acc, record.dt, highpass_hz)
    th = TimeHistory(d, v, a, record.dt, t0, name=record.name,
                     meta={"kind": "record", "source": record.source,
                           "component": record.component, "highpass_hz": highpass_hz or 0.0,
                           "window_s": list(window) if window else []})
    if scale_pga is not None and scale_pgd is not None:
        raise InputError("give either a target PGA or a target PGD, not both")
    s = 1.0
    if scale_pga is not None:
        s = require_positive("target PGA", scale_pga, "m/s^2") / th.summary()["pga_m_s2"]
    elif scale_pgd is not None:
        s = require_positive("target PGD", scale_pgd, "m") / th.summary()["pgd_m"]
    s *= factor
    return th.scaled(s) if s != 1.0 else th


# ------------------------------------------------------------------------ kernel table
TIME_ROWS = layout.TIME_ROWS


def time_table(lateral: TimeHistory | None, vertical: TimeHistory | None, dt: float,
               t_end: float):
    """Sample track motion on a uniform grid for the kernels: ``(t0, dt, table[4, n])`` with
    rows TIME_ROWS. Past its end a history holds its displacement and has zero velocity."""
    require_positive("table dt", dt, "s")
    n = int(math.ceil(t_end / dt)) + 1
    t = dt * np.arange(n)
    table = np.zeros((layout.N_TT, n))
    for kd, kv, th in ((layout.TT_LAT, layout.TT_LAT_V, lateral),
                       (layout.TT_VER, layout.TT_VER_V, vertical)):
        if th is None:
            continue
        table[kd] = np.interp(t, th.time, th.disp, left=0.0, right=th.disp[-1])
        table[kv] = np.interp(t, th.time, th.vel, left=0.0, right=0.0)
    return 0.0, dt, np.ascontiguousarray(table)
