"""How sure is the limit: the derailment-limit curve of a Latin-hypercube sample of the
vehicle's uncertain values (each value's ``range`` in the vehicle file), the band of the
limits per frequency, the fragility curves P(derailment | amplitude) and the parameters'
influence (docs/uncertainty.md).

Every sample's limit at every frequency comes from the curve's own search and is proven by
its own runs (``derail.studies.limit_curve``); the nominal curve (every value at its own)
is computed first, and a sample's search at a frequency starts from the nominal limit there
scaled by the ratio the sample showed at the frequency before (the guess only places the
first runs). A sample is one task: its values and its search are fixed by the inputs and
the seed alone, so any engine and worker count gives the same limits. The study is kept
sample by sample in one store (``derail.studies.store``): a rerun with the same inputs
resumes, Ctrl-C keeps the finished samples only.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from dataclasses import dataclass, field

import numpy as np

from derail.errors import InputError
from derail.kernels.layout import MODE_NAMES, PLANE_MODE_NAMES
from derail.studies.executor import Executor
from derail.studies.records import CurvePoint, Record

KIND = "uncertainty study"
#: a span wider than this factor is sampled log-uniformly (uniform in the logarithm)
LOG_SPAN = 3.0
#: the percentiles of the band
PERCENTILES = (5.0, 50.0, 95.0)
#: the modes every band reports a share of (others, such as lift, only where they occur)
MODES = ("jumping", "mounting", "overturning")
#: the nominal curve's key in the store
NOMINAL = -1


@dataclass(frozen=True)
class SampleCurve(Record):
    """One sample's curve (``sample`` -1: the nominal one): the sampled values (SI, the
    vehicle file's names) and the proven point of every frequency."""

    sample: int
    values: dict
    points: list = field(default_factory=list)

    @classmethod
    def _read(cls, name, value):
        if name == "points":
            return [CurvePoint.from_dict(p) for p in value]
        return value


# ----------------------------------------------------------------------------- sampling
def ranged(vehicle) -> list:
    """The names of the vehicle's ranged values, in the file's order."""
    return [k for k in vehicle.values if k in vehicle.ranges]


def log_scaled(lo: float, hi: float) -> bool:
    """A span sampled uniformly in the logarithm: wider than a factor LOG_SPAN."""
    return lo > 0.0 and hi > LOG_SPAN * lo


def draw(vehicle, n: int, seed: int) -> list:
    """``n`` samples of the ranged values: a scrambled Latin hypercube (scipy.stats.qmc,
    seeded) over the spans that are not collapsed, uniform or log-uniform (``log_scaled``);
    a collapsed range (low = high) gives the value itself. One dict per sample."""
    names = ranged(vehicle)
    free = [k for k in names if vehicle.ranges[k][0] < vehicle.ranges[k][1]]
    u = _hypercube(len(free), n, seed) if free else np.zeros((n, 0))
    out = []
    for row in u:
        vals = {k: vehicle.values[k] for k in names}
        for x, k in zip(row, free, strict=True):
            lo, hi = vehicle.ranges[k]
            vals[k] = (float(math.exp(math.log(lo) + x * math.log(hi / lo)))
                       if log_scaled(lo, hi) else float(lo + x * (hi - lo)))
        out.append(vals)
    return out


def _hypercube(d: int, n: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    try:  # scipy >= 1.15 names the generator rng
        sampler = qmc.LatinHypercube(d=d, scramble=True, rng=np.random.default_rng(seed))
    except TypeError:
        sampler = qmc.LatinHypercube(d=d, scramble=True, seed=np.random.default_rng(seed))
    return sampler.random(n)


# ----------------------------------------------------------------------------- the study
@dataclass
class UncertaintyOptions:
    """The curve every sample runs (``curve``), how many samples and the seed."""

    curve: object  # CurveOptions
    samples: int = 64
    seed: int = 1

    def validated(self):
        for name, v, lo in (("--samples", self.samples, 1), ("--seed", self.seed, 0)):
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise InputError(f"{name} must be a whole number >= {lo}, got {v!r}")
        if self.samples > 100000:
            raise InputError(f"--samples {self.samples} is more than this study is for "
                             "(at most 100000)")
        self.curve = self.curve.validated()
        if self.curve.grid_amplitudes is not None:
            raise InputError("the uncertainty study finds each sample's limit by search; "
                             "it takes no grid")
        veh = vehicle_of(self.curve)
        if not veh.ranges:
            raise InputError("the vehicle has no ranged value: give an uncertain value "
                             "range = [low, high] and range_source = \"...\"", path=veh.path)
        return self


def vehicle_of(curve_opts):
    """The vehicle the curve's runs use, with the curve's own overrides."""
    from derail.studies.options import base_scenario
    from derail.vehicle.parameters import load_vehicle

    veh = base_scenario(curve_opts).get("vehicle", {})
    return load_vehicle(veh.get("file") or veh.get("name", "shinkansen"),
                        veh.get("overrides") or None)


def sample_options(curve_opts, values: dict):
    """The curve options of one sample: the curve's with the sampled values as overrides."""
    from derail.run.scenario import merge

    sc = dict(curve_opts.scenario or {})
    over = {**(sc.get("vehicle", {}).get("overrides") or {}), **values}
    return dataclasses.replace(curve_opts, scenario=merge(sc, {"vehicle": {"overrides": over}}))


def open_store(path, uo: UncertaintyOptions):
    from derail.studies import curve_file, store

    veh = vehicle_of(uo.curve)
    expected = dict(enumerate(draw(veh, uo.samples, uo.seed)))

    def verify(s: SampleCurve):
        return unproven(s, uo, expected)

    prov = {**curve_file.provenance(uo.curve), "samples": uo.samples, "seed": uo.seed}
    return store.Store(path, KIND, prov, key=lambda s: int(s["sample"]),
                       options={**dataclasses.asdict(uo.curve), "samples": uo.samples,
                                "seed": uo.seed},
                       layout=lambda h, pts: _layout(h, pts, uo, veh), record=SampleCurve,
                       verify=verify)


def unproven(s: SampleCurve, uo: UncertaintyOptions, expected: dict) -> str | None:
    """What is wrong with a sample read back (None: nothing): values other than its draw,
    a frequency missing, a point its own runs do not prove."""
    from derail.studies.curve_file import unproven as point_unproven

    if s.sample != NOMINAL and s.values != expected.get(s.sample):
        return f"sample {s.sample}: values other than the seed's draw"
    if sorted(p.frequency_hz for p in s.points) != sorted(uo.curve.frequencies):
        return f"sample {s.sample}: not every frequency"
    for p in s.points:
        if p.method == "censored":
            top = [r for r in p.runs if abs(r.amplitude_m - uo.curve.amp_max) < 1e-12]
            if not top or top[0].derailed:
                return f"sample {s.sample}: {p.frequency_hz:g} Hz no safe run at amp_max"
            continue
        why = point_unproven(p, uo.curve)
        if why:
            return f"sample {s.sample}: {why}"
    return None


def solve_sample(evaluate, opts, nominal: dict, stop=None, on_run=None) -> list:
    """One sample's points, frequency by frequency (sorted): each search's first guess is
    the nominal limit scaled by the ratio of the sample's limit to the nominal one at the
    frequency before. A frequency where amp_max does not derail is censored (its limit inf)."""
    from derail.studies.limit_curve import BracketError, solve_point
    from derail.studies.search import margin_parts, relative_slope

    out, ratio = [], 1.0
    for f in sorted(opts.frequencies):
        nom = nominal[f]
        guess = nom.limit_amplitude_m * ratio if math.isfinite(nom.limit_amplitude_m) else None
        slope = relative_slope(nom.runs, margin_parts(opts.criterion))
        cb = (lambda r, n, f=f: on_run(f, r, n)) if on_run is not None else None
        try:
            p = solve_point(evaluate, f, opts, cb, guess=guess, slope=slope)
        except BracketError as exc:
            if not exc.safe_at_max:
                raise
            p = CurvePoint(frequency_hz=f, limit_amplitude_m=math.inf, mode="", wheel=-1,
                           rocking=False, non_monotonic=False, method="censored",
                           runs=exc.runs)
        out.append(p)
        if math.isfinite(p.limit_amplitude_m) and math.isfinite(nom.limit_amplitude_m):
            ratio = p.limit_amplitude_m / nom.limit_amplitude_m
    return out


def _sample_task(opts_dict, values, nominal):
    """One Dask task: a sample's curve on the worker (``nominal`` {f: point dict})."""
    from derail.studies.limit_curve import CurveOptions, Evaluator

    opts = CurveOptions(**opts_dict)
    nom = {float(f): CurvePoint.from_dict(p) for f, p in nominal.items()}
    return solve_sample(Evaluator(opts), opts, nom)


def uncertainty(uo: UncertaintyOptions, out=None, *, workers=None, scheduler=None,
                progress=None, resume: bool = True) -> dict:
    """Run (or resume) the study; returns {"nominal": [points], "samples": [SampleCurve],
    "parameters": [names], "options": uo}. ``progress(curves done, curves, note)``."""
    uo = uo.validated()
    executor = Executor(workers, scheduler)
    st = open_store(out, uo) if out is not None else None
    if st is not None:
        st.load(fresh=not resume)
    try:
        return _study(uo, executor, st, progress)
    finally:
        if st is not None:
            st.close()


def _study(uo, executor, st, progress) -> dict:
    from derail.studies.limit_curve import Evaluator, _sweep

    veh = vehicle_of(uo.curve)
    values = draw(veh, uo.samples, uo.seed)
    done = dict(st.points) if st is not None else {}
    total = uo.samples + 1
    lock = threading.RLock()

    def report(note):
        if progress is not None:
            with lock:
                progress(len(done), total, note)  # the nominal curve and the samples

    def keep(s: SampleCurve):
        if st is not None:
            st.add(s)  # saved before it is counted
        with lock:
            done[s.sample] = s
            lims = ", ".join(_mm(p.limit_amplitude_m) for p in s.points)
            report(f"{'nominal' if s.sample == NOMINAL else f'sample {s.sample + 1}'} done: "
                   f"{lims} mm")

    if NOMINAL not in done:
        pts = _sweep(uo.curve, executor, None, 0,
                     lambda d, n, note: report(f"nominal curve, {d} of {n} points"
                                               + (f": {note}" if note else "")))
        keep(SampleCurve(sample=NOMINAL, values={k: veh.values[k] for k in ranged(veh)},
                         points=pts))
    else:
        report(f"{len(done) - 1} of {uo.samples} samples read back")
    nominal = {p.frequency_hz: p for p in done[NOMINAL].points}
    todo = [k for k in range(uo.samples) if k not in done]

    def one(k):
        opts = sample_options(uo.curve, values[k])
        ev = Evaluator(opts, stop=executor.stop)

        def on_run(f, r, n):
            how = "derails" if r.derailed else "safe"
            report(f"sample {k + 1}: {f:g} Hz, run {n}: {_mm(r.amplitude_m)} mm {how}")

        return solve_sample(ev, opts, nominal, on_run=on_run)

    def remote(k):
        return (_sample_task, dataclasses.asdict(sample_options(uo.curve, values[k])),
                values[k], {f: p.to_dict() for f, p in nominal.items()})

    for k, pts in executor.map(one, todo, remote):
        keep(SampleCurve(sample=k, values=values[k], points=pts))
    return {"nominal": done[NOMINAL].points, "parameters": ranged(veh), "options": uo,
            "samples": [done[k] for k in sorted(done) if k != NOMINAL]}


def _mm(a: float) -> str:
    return f"{a * 1e3:.0f}" if math.isfinite(a) else "none"


# ------------------------------------------------------------------------------ analysis
def limits(samples, freqs) -> np.ndarray:
    """[sample, frequency] limit amplitudes [m] (inf: censored, no derailment to amp_max)."""
    return np.array([[next(p.limit_amplitude_m for p in s.points if p.frequency_hz == f)
                      for f in freqs] for s in samples], dtype=float).reshape(len(samples),
                                                                                len(freqs))


def modes(samples, freqs) -> list:
    """[sample][frequency] mode names ("none" where censored)."""
    return [[next(p.mode or "none" for p in s.points if p.frequency_hz == f) for f in freqs]
            for s in samples]


def band(result) -> dict:
    """The band: per frequency the nominal limit, the percentiles of the samples' limits,
    the share of each mode and the count of rocking limits; the fragility fits."""
    freqs = sorted(result["options"].curve.frequencies)
    lim = limits(result["samples"], freqs)
    md = modes(result["samples"], freqs)
    n = lim.shape[0]
    pct = {f"p{q:02.0f}_m": (np.percentile(lim, q, axis=0).tolist() if n else [math.nan] *
                              len(freqs)) for q in PERCENTILES}
    names = list(MODES) + sorted({m for row in md for m in row} - set(MODES))
    share = {m: [sum(row[j] == m for row in md) / n if n else math.nan
                 for j in range(len(freqs))] for m in names}
    nominal = {p.frequency_hz: p for p in result["nominal"]}
    return {"frequency_hz": freqs,
            "nominal_m": [nominal[f].limit_amplitude_m for f in freqs], **pct,
            "mode_share": share, "samples": n,
            "rocking": [sum(bool(p.rocking) for s in result["samples"] for p in s.points
                            if p.frequency_hz == f) for f in freqs],
            "fragility": [fragility(lim[:, j]) for j in range(len(freqs))]}


def fragility(limits_m) -> dict:
    """The lognormal fragility curve P(derailment | A) = Phi(ln(A / theta) / beta) fitted by
    maximum likelihood to the samples' limits (the amplitude at which each derails): theta
    the median [m], beta the standard deviation of ln(limit) (ddof 0); censored limits (no
    derailment up to amp_max) are left out and counted."""
    a = np.asarray(limits_m, dtype=float)
    ok = a[np.isfinite(a) & (a > 0)]
    if ok.size == 0:
        return {"theta_m": math.nan, "beta": math.nan, "n": 0, "censored": int(a.size)}
    ln = np.log(ok)
    return {"theta_m": float(np.exp(ln.mean())), "beta": float(ln.std()), "n": int(ok.size),
            "censored": int(a.size - ok.size)}


def influence(result) -> dict:
    """Per frequency the partial rank correlation (PRCC) of every sampled parameter with the
    limit, strongest first: [(name, prcc, p-value)]. Needs more samples than parameters + 2
    ({} otherwise)."""
    from scipy import stats

    samples = result["samples"]
    names = [k for k in result["parameters"]
             if len({s.values[k] for s in samples}) > 1]
    freqs = sorted(result["options"].curve.frequencies)
    n, k = len(samples), len(names)
    if k == 0 or n < k + 3:
        return {}
    x = np.column_stack([stats.rankdata([s.values[p] for s in samples]) for p in names])
    lim = limits(samples, freqs)
    out = {}
    for j, f in enumerate(freqs):
        y = stats.rankdata(lim[:, j])
        rows = []
        for i, name in enumerate(names):
            others = np.column_stack([np.ones(n), np.delete(x, i, axis=1)])
            rx = x[:, i] - others @ np.linalg.lstsq(others, x[:, i], rcond=None)[0]
            ry = y - others @ np.linalg.lstsq(others, y, rcond=None)[0]
            den = math.sqrt(float(rx @ rx) * float(ry @ ry))
            r = float(rx @ ry) / den if den > 0 else 0.0
            dof = n - 2 - (k - 1)
            t = r * math.sqrt(dof / max(1e-300, 1.0 - r * r))
            rows.append((name, r, float(2.0 * stats.t.sf(abs(t), dof))))
        out[f] = sorted(rows, key=lambda row: -abs(row[1]))
    return out


# ------------------------------------------------------------------------------ the file
#: the mode flags of the file: the 39-DOF modes, then the plane models' own
MODE_FLAGS = tuple(m or "none" for m in MODE_NAMES) + tuple(
    m for m in PLANE_MODE_NAMES if m and m not in MODE_NAMES)


def _layout(h, pts, uo, veh) -> None:
    """samples x frequencies: limit, mode (flags), rocking, runs; per sample its values with
    units; the nominal curve and the band per frequency."""
    from derail.io import hdf5_axis, hdf5_column
    from derail.vehicle.parameters import REQUIRED

    samples = [s for s in pts if s.sample != NOMINAL]
    freqs = sorted(uo.curve.frequencies)
    fa = hdf5_axis(h, "frequency_hz", np.array(freqs, dtype=float), "Hz",
                   "frequency of the shaking")
    sa = hdf5_axis(h, "sample", np.array([s.sample for s in samples], dtype=np.int64), "1",
                   "sample of the Latin hypercube (0-based)")
    lim = limits(samples, freqs)
    md = modes(samples, freqs)
    code = np.array([[MODE_FLAGS.index(m) for m in row] for row in md],
                    dtype=np.int8).reshape(lim.shape)
    flags = {"flag_values": np.arange(len(MODE_FLAGS), dtype=np.int8),
             "flag_meanings": " ".join(m.replace("/", "_over_") for m in MODE_FLAGS)}
    by = {(s.sample, p.frequency_hz): p for s in samples for p in s.points}
    rock = np.array([[by[(s.sample, f)].rocking for f in freqs] for s in samples],
                    dtype=np.int8).reshape(lim.shape)
    runs = np.array([[len(by[(s.sample, f)].runs) for f in freqs] for s in samples],
                    dtype=np.int64).reshape(lim.shape)
    for name, data, units, long_name, extra in (
            ("limit_amplitude_m", lim, "m", "limit amplitude (0-peak) of the lateral shaking "
             "(inf: no derailment up to amp_max)", {}),
            ("mode", code, "1", "derailment mode at the limit", flags),
            ("rocking", rock, "1", "a side rocked off its rails before the derailment",
             {"flag_values": np.array([0, 1], np.int8), "flag_meanings": "no rocking"}),
            ("runs", runs, "1", "runs of the search", {})):
        d = h.create_dataset(name, data=data)
        d.attrs.update({"units": units, "long_name": long_name, **extra})
        d.dims[0].attach_scale(sa)
        d.dims[1].attach_scale(fa)
    units = {f"{sec}.{key}": u for sec, keys in REQUIRED.items() for key, u in keys.items()}
    g = h.create_group("parameters")
    ga = hdf5_axis(g, "sample", np.array([s.sample for s in samples], dtype=np.int64), "1",
                   "sample of the Latin hypercube (0-based)")
    for k in ranged(veh):
        lo, hi = veh.ranges[k]
        d = hdf5_column(g, k, np.array([s.values[k] for s in samples], dtype=float), ga,
                        units[k], f"{k} of the sample",
                        range=np.array([lo, hi]), nominal=veh.values[k],
                        distribution="log-uniform" if log_scaled(lo, hi) else "uniform",
                        range_source=veh.range_sources[k])
    nom = next((s for s in pts if s.sample == NOMINAL), None)
    if nom is not None and samples:
        b = band({"nominal": nom.points, "samples": samples, "options": uo,
                  "parameters": ranged(veh)})
        hdf5_column(h, "nominal_limit_m", np.array(b["nominal_m"]), fa, "m",
                    "limit amplitude of the nominal vehicle")
        for q in PERCENTILES:
            key = f"p{q:02.0f}_m"
            hdf5_column(h, key, np.array(b[key]), fa, "m",
                        f"{q:g} % percentile of the samples' limit")
        for m, v in b["mode_share"].items():
            hdf5_column(h, f"share_{m}", np.array(v), fa, "1",
                        f"share of the samples that derail at the limit by {m}")
        for key in ("theta_m", "beta"):
            hdf5_column(h, f"fragility_{key}", np.array([x[key] for x in b["fragility"]]),
                        fa, "m" if key == "theta_m" else "1",
                        "lognormal fragility " + ("median" if key == "theta_m" else
                                                  "log standard deviation"))


# ------------------------------------------------------------------------------ tables
#: the paper's stated limits at 1.5 Hz (section 6(4)): (frequency [Hz], amplitude [m], what)
PAPER_POINTS = ((1.5, 0.080, "about 80 mm at 1.5 Hz (direct)"),
                (1.5, 0.055, "55 mm at 1.5 Hz (indirect criteria)"))


def write_tables(result, b: dict, infl: dict, folder) -> list:
    """uncertainty_samples.csv (a row per sample and frequency, with the sample's values),
    uncertainty_band.csv (a row per frequency), uncertainty_influence.csv (a row per
    frequency and parameter, strongest first); returns the paths."""
    from pathlib import Path

    folder = Path(folder)
    names = result["parameters"]
    rows = [",".join(["sample", "frequency_hz", "limit_amplitude_m", "mode", "rocking",
                      "runs"] + names)]
    for s in result["samples"]:
        for p in sorted(s.points, key=lambda p: p.frequency_hz):
            rows.append(",".join([str(s.sample), f"{p.frequency_hz:g}",
                                  f"{p.limit_amplitude_m:.6g}", p.mode or "none",
                                  str(int(p.rocking)), str(len(p.runs))]
                                 + [f"{s.values[k]:.6g}" for k in names]))
    paths = [folder / "uncertainty_samples.csv", folder / "uncertainty_band.csv",
             folder / "uncertainty_influence.csv"]
    from derail.io import write_text

    write_text(paths[0], "\n".join(rows) + "\n")
    shares = list(b["mode_share"])
    rows = [",".join(["frequency_hz", "nominal_m", "p05_m", "p50_m", "p95_m"]
                     + [f"share_{m}" for m in shares] + ["fragility_theta_m",
                                                         "fragility_beta"])]
    for j, f in enumerate(b["frequency_hz"]):
        rows.append(",".join([f"{f:g}"] + [f"{b[k][j]:.6g}" for k in ("nominal_m", "p05_m",
                                                                       "p50_m", "p95_m")]
                             + [f"{b['mode_share'][m][j]:.4g}" for m in shares]
                             + [f"{b['fragility'][j]['theta_m']:.6g}",
                                f"{b['fragility'][j]['beta']:.4g}"]))
    write_text(paths[1], "\n".join(rows) + "\n")
    rows = ["frequency_hz,rank,parameter,prcc,p_value"]
    for f, ranked in infl.items():
        rows += [f"{f:g},{k + 1},{name},{r:.4f},{pv:.3g}"
                 for k, (name, r, pv) in enumerate(ranked)]
    write_text(paths[2], "\n".join(rows) + "\n")
    return paths


def read_uncertainty(path) -> dict:
    """A study file read back as ``uncertainty`` returns it (the nominal curve, the samples,
    the parameters, the options), or an InputError naming the file."""
    from derail.studies import store
    from derail.studies.limit_curve import CurveOptions

    d = store.read(path, KIND)
    try:
        o = dict(d["options"])
        uo = UncertaintyOptions(CurveOptions(**{k: v for k, v in o.items()
                                                if k not in ("samples", "seed")}),
                                samples=int(o["samples"]), seed=int(o["seed"]))
        pts = {p["sample"]: SampleCurve.from_dict(p) for p in d["points"]}
    except (TypeError, ValueError, KeyError) as exc:
        raise InputError(f"holds a study this version cannot read ({exc})",
                         path=str(path)) from None
    if NOMINAL not in pts:
        raise InputError("holds no finished curve yet", path=str(path))
    return {"nominal": pts[NOMINAL].points, "parameters": list(pts[NOMINAL].values),
            "options": uo, "samples": [pts[k] for k in sorted(pts) if k != NOMINAL]}


def share_of_samples(result, test) -> float:
    """The share of the samples whose points satisfy ``test(points by frequency)``."""
    s = result["samples"]
    return sum(bool(test({p.frequency_hz: p for p in x.points})) for x in s) / len(s) \
        if s else math.nan
