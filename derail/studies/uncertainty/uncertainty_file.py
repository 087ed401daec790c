"""The file and the tables of an uncertainty study: samples x frequencies datasets with
units, the sampled values, the band per frequency (HDF5), three CSV tables, and the study
read back."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from derail.io import hdf5_axis, hdf5_column, write_csv
from derail.kernels.layout import MODE_NAMES, PLANE_MODE_NAMES
from derail.studies.uncertainty.band import PERCENTILES, band, limits, modes
from derail.studies.uncertainty.sampling import log_scaled, ranged

KIND = "uncertainty study"
#: the nominal curve's key in the store
NOMINAL = -1


#: the mode flags of the file: the 39-DOF modes, then the plane models' own
MODE_FLAGS = tuple(m or "none" for m in MODE_NAMES) + tuple(
    m for m in PLANE_MODE_NAMES if m and m not in MODE_NAMES)


def layout(h, pts, uo, veh) -> None:
    """samples x frequencies: limit, mode (flags), rocking, runs; per sample its values with
    units; the nominal curve and the band per frequency."""
    from derail.vehicle.parameters import OPTIONAL, REQUIRED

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
             "(inf: no derailment up to amp_max_m)", {}),
            ("mode", code, "1", "derailment mode at the limit", flags),
            ("rocking", rock, "1", "a side rocked off its rails before the derailment",
             {"flag_values": np.array([0, 1], np.int8), "flag_meanings": "no rocking"}),
            ("runs", runs, "1", "runs of the search", {})):
        d = h.create_dataset(name, data=data)
        d.attrs.update({"units": units, "long_name": long_name, **extra})
        d.dims[0].attach_scale(sa)
        d.dims[1].attach_scale(fa)
    units = {f"{sec}.{key}": u for sec, keys in (REQUIRED | OPTIONAL).items()
             for key, u in keys.items()}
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


#: the paper's stated limits at 1.5 Hz (section 6(4)): (frequency [Hz], amplitude [m], what)
PAPER_POINTS = ((1.5, 0.080, "about 80 mm at 1.5 Hz (direct)"),
                (1.5, 0.055, "55 mm at 1.5 Hz (indirect criteria)"))


def write_tables(result, b: dict, infl: dict, folder) -> list:
    """uncertainty_samples.csv (a row per sample and frequency, with the sample's values),
    uncertainty_band.csv (a row per frequency), uncertainty_influence.csv (a row per
    frequency and parameter, strongest first); returns the paths."""
    folder = Path(folder)
    names = list(result["parameters"])
    paths = [folder / "uncertainty_samples.csv", folder / "uncertainty_band.csv",
             folder / "uncertainty_influence.csv"]
    write_csv(paths[0], ["sample", "frequency_hz", "limit_amplitude_m", "mode", "rocking",
                         "runs"] + names,
              ([s.sample, f"{p.frequency_hz:g}", f"{p.limit_amplitude_m:.6g}",
                p.mode or "none", int(p.rocking), len(p.runs)]
               + [f"{s.values[k]:.6g}" for k in names]
               for s in result["samples"]
               for p in sorted(s.points, key=lambda p: p.frequency_hz)))
    shares = list(b["mode_share"])
    write_csv(paths[1], ["frequency_hz", "nominal_m", "p05_m", "p50_m", "p95_m"]
              + [f"share_{m}" for m in shares] + ["fragility_theta_m", "fragility_beta"],
              ([f"{f:g}"] + [f"{b[k][j]:.6g}" for k in ("nominal_m", "p05_m", "p50_m",
                                                         "p95_m")]
               + [f"{b['mode_share'][m][j]:.4g}" for m in shares]
               + [f"{b['fragility'][j]['theta_m']:.6g}", f"{b['fragility'][j]['beta']:.4g}"]
               for j, f in enumerate(b["frequency_hz"])))
    write_csv(paths[2], ["frequency_hz", "rank", "parameter", "prcc", "p_value"],
              ([f"{f:g}", k + 1, name, f"{r:.4f}", f"{pv:.3g}"]
               for f, ranked in infl.items() for k, (name, r, pv) in enumerate(ranked)))
    return paths
