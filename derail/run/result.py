"""The result of a run: trajectory, outcome, indirect indices, and its HDF5 file (written
atomically; every dataset carries its units and, where it has columns, their names)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from derail import __version__
from derail.errors import InputError
from derail.kernels import layout as L
from derail.kernels.layout import STATE_NAMES, STATE_UNITS
from derail.vehicle.criteria import nadal_limit

#: the per-wheel series a Result keeps (names of layout.WORK_NAMES)
WHEEL_FIELDS = ("P", "Q", "Tx", "T", "y_wr", "lift", "contact", "Q_guard", "Q_wheel",
                "gamma")
WHEEL_UNITS = {k: L.WORK_UNITS[L.WORK_NAMES.index(k)] for k in WHEEL_FIELDS}


#: the wheels as the paper counts them (wheelset 1 at the front; its right wheel first)
WHEEL_LABELS = tuple(f"wheelset {j + 1} {side}" for j in range(L.N_WHEELSET)
                     for side in ("right", "left"))


def wheel_label(i: int) -> str:
    """'the right wheel of wheelset 2' for array index i (docs/model.md)."""
    j, side = divmod(int(i), 2)
    return f"the {'right' if side == 0 else 'left'} wheel of wheelset {j + 1}"


def _labels(h, name, labels):
    import h5py

    d = h.create_dataset(name, data=np.array(labels, dtype=object), dtype=h5py.string_dtype())
    d.make_scale(name)
    return d


def _write_track(h, track: dict) -> None:
    """The track input of the run, as the kernel sampled it: the shaking in time (rows
    layout.TIME_ROWS from t0 every dt) and, if any, the irregularity in space (rows
    layout.SPACE_ROWS from x0 every dx)."""
    if not track:
        return
    g = h.create_group("track")
    g.attrs["note"] = "the run's own track input: derail.run.simulate.rerun replays the file alone"
    for k in ("t0", "dt", "x0", "dx", "use_irregularity"):
        g.attrs[k] = float(track[k])
    g.attrs["t0_units"] = g.attrs["dt_units"] = "s"
    g.attrs["x0_units"] = g.attrs["dx_units"] = "m"
    for name, rows, units, key in (("time_table", L.TIME_ROWS, ("m", "m/s", "m", "m/s"), "ttab"),
                                   ("space_table", L.SPACE_ROWS,
                                    ("m", "1", "m", "1", "m", "1"), "xtab")):
        d = g.create_dataset(name, data=np.asarray(track[key]), compression="gzip")
        d.attrs["rows"] = list(rows)
        d.attrs["units"] = list(units)


def _read_track(h) -> dict:
    if "track" not in h:
        return {}
    g = h["track"]
    out = {k: float(g.attrs[k]) for k in ("t0", "dt", "x0", "dx", "use_irregularity")}
    out["ttab"] = g["time_table"][()]
    out["xtab"] = g["space_table"][()]
    return out


def _write_kernel_parameters(h, named: dict) -> None:
    """The kernel's par vector as a group of named scalars, each with its unit and meaning."""
    g = h.create_group("kernel_parameters")
    for name, unit in zip(L.PAR_NAMES, L.PAR_UNITS, strict=True):
        if name in named:
            d = g.create_dataset(name, data=float(named[name]))
            d.attrs["units"] = unit
            d.attrs["meaning"] = L.PAR_MEANING[name]


@dataclasses.dataclass
class Result:
    time: np.ndarray
    state: np.ndarray
    wheel: dict
    status: int
    derailed: bool
    derail_mode: str
    derail_time: float
    derail_wheel: int
    message: str
    info: dict
    static_state: np.ndarray
    static_wheel_load: np.ndarray
    scenario: dict
    parameters: dict
    track: dict = dataclasses.field(default_factory=dict)
    #: a whole side was lifted above the flange height before the derailment (MODEL 12)
    derail_rocking: bool = False

    def column(self, name: str) -> np.ndarray:
        """One state column by name (layout.STATE_NAMES: ``wheelset1_y`` is the front
        wheelset's lateral displacement, ``body_roll_dot`` the car body's roll rate)."""
        if name not in STATE_NAMES:
            import difflib

            near = difflib.get_close_matches(str(name), STATE_NAMES, n=3)
            hint = f"did you mean {', '.join(near)}? " if near else ""
            raise InputError(f"no state column {name!r}: {hint}the columns are "
                             f"{', '.join(STATE_NAMES[:L.N_DOF])} and each with _dot")
        return self.state[:, STATE_NAMES.index(name)]

    def indices(self) -> dict:
        """Indirect indices the paper compares with, per wheel over the whole run (taken by the
        run loop at every coarse step, not from the decimated record): the largest Q/P, the
        largest Q/P held over 15 ms, the largest unloading 1 - P/P_s, lift and y_wr; Nadal's
        limit at the flange angle and the flange height."""
        ix = self.info["indices"]
        mu = self.parameters["friction"]
        g = self.parameters["flange_angle_rad"]
        return {"max_Q_over_P": np.array(ix["max_q_over_p"]),
                "max_Q_over_P_15ms": np.array(ix["max_q_over_p_15ms"]),
                "max_unloading": np.array(ix["max_unloading"]),
                "max_lift_m": np.array(ix["max_lift"]),
                "max_y_wr_m": np.array(ix["max_y_wr"]),
                "max_wheel_load_N": np.array(ix.get("max_wheel_load", [np.nan] * 8)),
                "nadal_Q_over_P": nadal_limit(g, mu),
                "flange_height_m": self.parameters["flange_height_m"]}

    def to_hdf5(self, path) -> Path:
        """Atomic write (temporary file, then rename), chunked and compressed. The file holds
        the track input the run used (``/track``) and labels its dimensions (HDF5 dimension
        scales: ``time``, ``state_name``, ``wheel``), so that it opens as an xarray Dataset
        through h5netcdf; wheels are labelled as the paper counts them, "wheelset 2 right"
        (array index i = 2 (j - 1) + side, side 0 right, 1 left, wheelset j from 1, front
        first)."""
        from derail.io import atomic_hdf5

        n = self.time.size
        with atomic_hdf5(path) as h:
            h.attrs["format"] = "derail trajectory"
            h.attrs["derail_version"] = __version__
            h.attrs["derailed"] = bool(self.derailed)
            h.attrs["derail_mode"] = self.derail_mode
            h.attrs["derail_time_s"] = self.derail_time
            h.attrs["derail_wheel"] = self.derail_wheel
            h.attrs["derail_rocking"] = bool(self.derail_rocking)
            h.attrs["status"] = self.status
            h.attrs["message"] = self.message
            h.attrs["scenario"] = json.dumps(self.scenario)
            h.attrs["parameters"] = json.dumps(self.parameters)
            h.attrs["info"] = json.dumps(self.info)
            rows = max(1, min(n, 4096))
            packed = {"compression": "gzip"} if n else {}
            t = h.create_dataset("time", data=self.time, chunks=(rows,) if n else None,
                                 **packed)
            t.attrs["units"] = "s"
            t.make_scale("time")
            names = _labels(h, "state_name", STATE_NAMES)
            d = h.create_dataset("state", data=self.state,
                                 chunks=(rows, self.state.shape[1]) if n else None, **packed)
            d.attrs["columns"] = list(STATE_NAMES)
            d.attrs["units"] = list(STATE_UNITS)
            d.dims[0].attach_scale(t)
            d.dims[1].attach_scale(names)
            d = h.create_dataset("static_state", data=self.static_state)
            d.attrs["columns"] = list(STATE_NAMES)
            d.attrs["units"] = list(STATE_UNITS)
            d = h.create_dataset("static_wheel_load", data=self.static_wheel_load)
            d.attrs["units"] = "N"
            g = h.create_group("wheel")
            g.attrs["order"] = ("index i = 2 (j - 1) + side of wheelset j = 1..4 (front first), "
                                "side 0 right, 1 left: the labels of /wheel/wheel; forces on "
                                "the rail, outward positive")
            wheels = _labels(g, "wheel", WHEEL_LABELS)
            gt = g.create_dataset("time", data=self.time)  # the group's own time axis
            gt.attrs["units"] = "s"
            gt.make_scale("time")
            for k in WHEEL_FIELDS:
                d = g.create_dataset(k, data=self.wheel[k], chunks=(rows, 8) if n else None,
                                     **packed)
                d.attrs["units"] = WHEEL_UNITS[k]
                d.dims[0].attach_scale(gt)
                d.dims[1].attach_scale(wheels)
            _write_kernel_parameters(h, self.parameters.get("par", {}))
            _write_track(h, self.track)
        return Path(path)


def read_result(path) -> Result:
    """A Result back from its HDF5 file."""
    import h5py

    if not Path(path).exists():
        raise InputError("no such file", path=str(path))
    try:
        h = h5py.File(path, "r")
    except OSError:
        raise InputError("not an HDF5 file (or not readable)", path=str(path)) from None
    with h:
        if h.attrs.get("format") != "derail trajectory":
            raise InputError("not a derail trajectory file", path=str(path))
        try:
            return _read(h)
        except KeyError as exc:
            raise InputError(f"a derail trajectory file without {exc.args[0]!s}: damaged, or "
                             "written by another version", path=str(path)) from None


def _read(h) -> Result:
    missing = [f"wheel/{k}" for k in WHEEL_FIELDS if f"wheel/{k}" not in h]
    missing += [k for k in ("time", "state", "static_state", "static_wheel_load") if k not in h]
    if missing:
        raise KeyError(", ".join(missing))
    return Result(time=h["time"][()], state=h["state"][()],
                  wheel={k: h["wheel"][k][()] for k in WHEEL_FIELDS},
                  status=int(h.attrs["status"]), derailed=bool(h.attrs["derailed"]),
                  derail_mode=str(h.attrs["derail_mode"]),
                  derail_time=float(h.attrs["derail_time_s"]),
                  derail_wheel=int(h.attrs["derail_wheel"]),
                  derail_rocking=bool(h.attrs.get("derail_rocking", False)),
                  message=str(h.attrs["message"]), info=json.loads(h.attrs["info"]),
                  static_state=h["static_state"][()],
                  static_wheel_load=h["static_wheel_load"][()],
                  scenario=json.loads(h.attrs["scenario"]),
                  parameters=json.loads(h.attrs["parameters"]), track=_read_track(h))
