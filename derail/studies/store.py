"""The limit-curve file and what a curve's numbers depend on: points written whole and
atomically after every finished point, read back only for the same inputs (``provenance``),
and the CSV table."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import threading
from pathlib import Path

import numpy as np

from derail import __version__
from derail.errors import InputError
from derail.kernels.layout import MARGIN_NAMES

#: each run's safety margins (kernels.layout.MARGIN_NAMES): the largest share of each
#: derailment threshold it reached, above 1 for the one it derailed on
RUN_MARGINS = tuple("margin_" + k for k in MARGIN_NAMES)
#: what a point keeps of the derailing run at its limit
POINT_FROM_RUN = ("time_s", "max_q_over_p", "max_q_over_p_15ms", "max_unloading", "mode_load",
                  "max_lift_m", "side_lift_m")


def _digest(text) -> str:
    data = text if isinstance(text, bytes) else str(text).encode()
    return hashlib.sha256(data).hexdigest()[:16]


def _file_digest(path) -> str:
    try:
        return _digest(Path(path).read_bytes())
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", path=str(path)) from None


_CODE_DIGEST: list = []


def code_digest() -> str:
    """A digest of the package's source files: a change of code is a change of numbers."""
    if not _CODE_DIGEST:
        root = Path(__file__).resolve().parent.parent  # the derail package
        h = hashlib.sha256()
        for p in sorted(root.rglob("*.py")):
            h.update(str(p.relative_to(root)).encode())
            h.update(p.read_bytes())
        _CODE_DIGEST.append(h.hexdigest()[:16])
    return _CODE_DIGEST[0]


def _named_files(node, where="scenario"):
    """Every ``file = ...`` in a scenario dict, with its dotted place."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k == "file" and isinstance(v, str):
                yield where, v
            else:
                yield from _named_files(v, f"{where}.{k}")


def provenance(opts) -> dict:
    """What the curve's numbers depend on, each by a digest: the options, the contents of the
    vehicle, profile, material and any other named file, the package's code and version."""
    from derail.contact.materials import MATERIAL_DIR
    from derail.contact.profiles import load_profile
    from derail.studies.limit_curve import base_scenario
    from derail.vehicle.parameters import load_vehicle

    sc = base_scenario(opts)
    veh = sc.get("vehicle", {})
    vehicle = load_vehicle(veh.get("file") or veh.get("name", "shinkansen"))
    tr = sc.get("track", {})
    out = {"options": opts.key(), "vehicle file": _file_digest(vehicle.path),
           "wheel profile": load_profile(tr.get("wheel", "shinkansen"), "wheel").digest(),
           "rail profile": load_profile(tr.get("rail", "jis60"), "rail").digest(),
           "material file": _file_digest(MATERIAL_DIR / "steel.toml"),
           "package code": code_digest(), "derail version": __version__}
    for where, f in _named_files(opts.scenario or {}):
        out[f"{where} file"] = _file_digest(f)
    return out


# ------------------------------------------------------------------------- storage
class CurveFile:
    """The result file: written whole, atomically, after every point."""

    FIELDS = ("frequency_hz", "limit_amplitude_m") + POINT_FROM_RUN
    UNITS = {"frequency_hz": "Hz", "limit_amplitude_m": "m", "time_s": "s", "max_q_over_p": "1",
             "max_q_over_p_15ms": "1", "max_unloading": "1", "mode_load": "1 (of P_s)",
             "max_lift_m": "m", "amplitude_m": "m", "max_y_wr_m": "m", "wall_s": "s",
             "side_lift_m": "m (the higher side's lowest wheel)"}

    def __init__(self, path, opts):
        self.path = Path(path)
        self.opts = opts
        self.provenance = provenance(opts)
        self.points: dict[float, dict] = {}
        self.lock = threading.Lock()

    def load_finished(self, fresh: bool = False) -> int:
        """Read back the finished points of the same inputs. A file of other inputs, or one
        that cannot be read, stops the command with a message saying what differs, unless
        ``fresh`` (then it is replaced when the first point finishes)."""
        import h5py

        if fresh or not self.path.exists():
            return 0
        hint = "rerun with --fresh to replace it, or give another --out"
        try:
            with h5py.File(self.path, "r") as h:
                if h.attrs.get("format") != "derail limit curve":
                    raise InputError(f"not a derail limit-curve file; {hint}", path=str(self.path))
                stored = json.loads(h.attrs.get("provenance", "{}"))
                options = json.loads(h.attrs["options"])
                points = json.loads(h.attrs["points"])
        except (OSError, KeyError, ValueError) as exc:
            raise InputError(f"cannot read this limit-curve file ({type(exc).__name__}: "
                             f"damaged or truncated?); {hint}", path=str(self.path)) from None
        changed = [k for k in sorted(set(stored) | set(self.provenance))
                   if stored.get(k) != self.provenance.get(k)]
        if changed:
            what = []
            for k in changed:
                if k == "options":
                    now = self.opts.options_dict()
                    options.pop("frequencies", None)  # a curve may grow by frequencies
                    diff = sorted(o for o in set(now) | set(options)
                                  if json.dumps(now.get(o), default=str)
                                  != json.dumps(options.get(o), default=str))
                    what.append(f"options changed ({', '.join(diff) or 'version'})")
                else:
                    what.append(f"{k} changed")
            raise InputError(f"holds a curve of other inputs ({'; '.join(what)}); {hint}",
                             path=str(self.path))
        for p in points:
            self.points[float(p["frequency_hz"])] = p
        return len(self.points)

    def add(self, point: dict) -> None:
        with self.lock:
            self.points[float(point["frequency_hz"])] = point
            self.write()

    def sorted_points(self):
        return [self.points[f] for f in sorted(self.points)]

    def write(self) -> None:
        from derail.io import atomic_hdf5

        pts = self.sorted_points()
        units = self.UNITS
        with atomic_hdf5(self.path) as h:
            h.attrs["format"] = "derail limit curve"
            h.attrs["derail_version"] = __version__
            h.attrs["options_key"] = self.opts.key()
            h.attrs["provenance"] = json.dumps(self.provenance)
            h.attrs["options"] = json.dumps(dataclasses.asdict(self.opts), default=str)
            h.attrs["points"] = json.dumps(pts, default=float)
            for k in self.FIELDS:
                d = h.create_dataset(k, data=np.array([p[k] for p in pts], dtype=float))
                d.attrs["units"] = units[k]
            h.create_dataset("mode", data=np.array([p["mode"] for p in pts], dtype="S16"))
            h.create_dataset("non_monotonic",
                             data=np.array([p["non_monotonic"] for p in pts], dtype=bool))
            h.create_dataset("rocking", data=np.array([p.get("rocking", False) for p in pts],
                                                      dtype=bool))
            runs = [r for p in pts for r in p["runs"]]
            g = h.create_group("runs")
            for k in ("frequency_hz", "amplitude_m") + POINT_FROM_RUN + ("max_y_wr_m", "wall_s"):
                d = g.create_dataset(k, data=np.array([r[k] for r in runs], dtype=float))
                d.attrs["units"] = units[k]
            for k in RUN_MARGINS:  # NaN for the plane models
                d = g.create_dataset(k, data=np.array([r.get(k, np.nan) for r in runs],
                                                      dtype=float))
                d.attrs["units"] = "1 (of the derailment threshold)"
            for k in ("derailed", "rocking"):
                g.create_dataset(k, data=np.array([r.get(k, False) for r in runs], dtype=bool))
            g.create_dataset("mode", data=np.array([r["mode"] for r in runs], dtype="S16"))


def read_curve(path) -> dict:
    """Points of a curve file (for comparison plots and CSV)."""
    import h5py

    if not Path(path).exists():
        raise InputError("no such limit-curve file", path=str(path))
    try:
        with h5py.File(path, "r") as h:
            if h.attrs.get("format") != "derail limit curve":
                raise InputError("not a derail limit-curve file", path=str(path))
            return {"points": json.loads(h.attrs["points"]),
                    "options": json.loads(h.attrs["options"])}
    except (OSError, KeyError, ValueError):
        raise InputError("cannot read the limit-curve file (damaged or truncated?)",
                         path=str(path)) from None


def to_csv(points, path) -> None:
    """The curve as a table; the wheel as the paper counts it ("wheelset 2 right")."""
    from derail.run.result import WHEEL_LABELS

    cols = ("frequency_hz", "limit_amplitude_m", "mode", "rocking", "wheel") + (
        POINT_FROM_RUN + ("non_monotonic",))
    lines = [",".join(cols)]
    for p in points:
        w = int(p["wheel"])
        row = [f"{p['frequency_hz']:.6g}", f"{p['limit_amplitude_m']:.6g}", p["mode"],
               str(int(p.get("rocking", False))),
               WHEEL_LABELS[w] if 0 <= w < len(WHEEL_LABELS) else ""]
        row += [f"{p.get(k, float('nan')):.6g}" for k in POINT_FROM_RUN]
        row.append(str(int(p["non_monotonic"])))
        lines.append(",".join(row))
    Path(path).write_text("\n".join(lines) + "\n")
