"""Wheel and rail profiles: the convention, the CSV format, SIMPACK readers, validation.

Convention (one for both kinds; frames of MODEL section 1, seen for the left wheel and rail):

* ``y`` [mm in files, m in memory] lateral, positive outward (toward the field side);
* ``z`` [mm in files, m in memory] up;
* wheel: y = 0 at the taping line, z = -(radius - nominal radius) (the flange hangs below, on
  the inner side y < 0); the flange back is the smallest y unless the file says otherwise;
* rail: any origin; the head's highest point and gauge point are found from the points. A rail
  is given uninclined unless its file says ``inclined: true`` (the Manchester .prr is canted).

The right-hand wheel and rail are the mirror images; the tables serve both (MODEL section 7).

CSV format (``data/profiles/*.csv``): ``#`` comment lines, of which ``# key: value`` lines are
metadata (``kind`` wheel|rail, ``name``, ``units`` mm, ``source``, ``flange_back_mm``,
``gauge_depth_mm``, ``inclined``), then a header line ``y_mm,z_mm`` and one point a line, y
strictly increasing.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np

from derail._data import DATA
from derail.errors import InputError

PROFILE_DIR = DATA / "profiles"
MIN_POINTS = 20
#: plausible lateral extents of a profile [mm] by kind
WIDTH_RANGE_MM = {"wheel": (60.0, 250.0), "rail": (30.0, 200.0)}
HEIGHT_RANGE_MM = {"wheel": (10.0, 60.0), "rail": (8.0, 200.0)}


@dataclasses.dataclass(frozen=True)
class Profile:
    """A validated profile in metres. ``y`` strictly increasing."""

    name: str
    kind: str  # "wheel" or "rail"
    y: np.ndarray
    z: np.ndarray
    source: str = ""
    flange_back: float | None = None  # wheel: y of the flange back [m]
    gauge_depth: float = 0.014        # rail: depth of the gauge point below the head top [m]
    inclined: bool = False            # rail: points already include the rail inclination

    def digest(self) -> str:
        """Content hash, for table cache keys."""
        from derail.provenance import digest

        return digest(self.kind, self.y, self.z,
                      repr((self.flange_back, self.gauge_depth, self.inclined)), length=64)


def validate_points(y_mm, z_mm, kind: str, where: str, lines=None) -> None:
    """Raise InputError naming ``where`` (and the line) unless the points make a usable profile."""
    if kind not in WIDTH_RANGE_MM:
        raise InputError(f"profile kind must be 'wheel' or 'rail', got {kind!r}", path=where)
    y = np.asarray(y_mm, dtype=float)
    z = np.asarray(z_mm, dtype=float)

    def line_of(i):
        return None if lines is None else lines[i]

    if y.size < MIN_POINTS:
        raise InputError(f"a profile needs at least {MIN_POINTS} points, found {y.size}",
                         path=where)
    bad = np.flatnonzero(~(np.isfinite(y) & np.isfinite(z)))
    if bad.size:
        raise InputError("value is not finite (NaN or inf)", path=where, line=line_of(bad[0]))
    d = np.diff(y)
    nonmono = np.flatnonzero(d <= 0.0)
    if nonmono.size:
        i = nonmono[0] + 1
        raise InputError(f"y must increase strictly from point to point (y = {y[i]:g} mm after "
                         f"{y[i - 1]:g} mm); reorder the points or drop duplicates",
                         path=where, line=line_of(i))
    width = y[-1] - y[0]
    height = z.max() - z.min()
    wlo, whi = WIDTH_RANGE_MM[kind]
    hlo, hhi = HEIGHT_RANGE_MM[kind]
    hint = ""
    if width < 1.0:
        hint = " (the values look like metres: profile files are in mm)"
    if not (wlo <= width <= whi):
        raise InputError(f"{kind} profile is {width:g} mm wide; expected {wlo:g} to {whi:g} mm"
                         + hint, path=where)
    if not (hlo <= height <= hhi):
        raise InputError(f"{kind} profile is {height:g} mm high; expected {hlo:g} to {hhi:g} mm"
                         + hint, path=where)
    jump = np.flatnonzero(np.hypot(d, np.diff(z)) > 10.0)
    if jump.size:
        raise InputError("gap of more than 10 mm between consecutive points",
                         path=where, line=line_of(jump[0] + 1))
    # z is up (docs/contact.md): a wheel's flange hangs below its taping line, a rail's head
    # falls away below its crown. A profile the other way up has its z axis flipped
    if kind == "wheel" and -z.min() < z.max():
        raise InputError(f"the wheel's flange must hang below its taping line (z up: the "
                         f"lowest point {z.min():g} mm should be the flange, down to about "
                         f"-30 mm, and the tread at most a few mm above 0; here the highest "
                         f"is {z.max():g} mm): the z axis looks flipped", path=where)
    if kind == "rail" and z.max() - z.min() > 0 and z.max() > -z.min():
        raise InputError(f"the rail's head must fall away below its crown (z up: crown near "
                         f"0, head sides down to about -40 mm; here from {z.min():g} to "
                         f"{z.max():g} mm): the z axis looks flipped", path=where)
    if kind == "wheel":
        z0 = float(np.interp(0.0, y, z)) if y[0] <= 0.0 <= y[-1] else None
        if z0 is None or abs(z0) > 1.0:
            raise InputError("wheel profile must pass through the taping line at y = 0, z = 0 "
                             f"(found z = {z0!r} mm at y = 0)", path=where)


def _parse_bool(text, where, line):
    t = text.strip().lower()
    if t in ("true", "yes", "1"):
        return True
    if t in ("false", "no", "0"):
        return False
    raise InputError(f"expected true or false, got {text!r}", path=where, line=line)


def read_csv_profile(path, kind: str | None = None) -> Profile:
    """Read a profile in this package's CSV format (mm)."""
    path = Path(path)
    where = str(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"cannot read profile file: {exc.strerror}", path=where) from None
    meta: dict[str, tuple[str, int]] = {}
    ys, zs, lines = [], [], []
    header_seen = False
    for no, raw in enumerate(text.splitlines(), start=1):
        s = raw.strip()
        if not s:
            continue
        if s.startswith("#"):
            m = re.match(r"#\s*([A-Za-z_]+)\s*:\s*(.*)$", s)
            if m:
                meta[m.group(1).lower()] = (m.group(2).strip(), no)
            continue
        if not header_seen and not re.match(r"^[-+0-9.]", s):
            cols = [c.strip().lower() for c in s.split(",")]
            if cols[:2] != ["y_mm", "z_mm"]:
                raise InputError(f"header must be 'y_mm,z_mm', got {s!r}", path=where, line=no)
            header_seen = True
            continue
        parts = [p for p in re.split(r"[,\s;]+", s) if p]
        if len(parts) < 2:
            raise InputError(f"expected two numbers 'y_mm,z_mm', got {s!r}", path=where, line=no)
        try:
            yv, zv = float(parts[0]), float(parts[1])
        except ValueError:
            raise InputError(f"not a number in {s!r}", path=where, line=no) from None
        ys.append(yv)
        zs.append(zv)
        lines.append(no)
    units = meta.get("units", ("mm", 0))
    if units[0].lower() != "mm":
        raise InputError(f"units must be mm, got {units[0]!r}", path=where, line=units[1])
    file_kind = meta.get("kind", (kind, 0))[0]
    if file_kind is None:
        raise InputError("profile kind unknown: add '# kind: wheel' or '# kind: rail'",
                         path=where)
    if kind is not None and file_kind != kind:
        raise InputError(f"expected a {kind} profile, the file says kind: {file_kind}",
                         path=where, line=meta["kind"][1])
    validate_points(ys, zs, file_kind, where, lines)
    if "points" not in meta:
        raise InputError("no '# points: N' line: the format states its point count, so that a "
                         "truncated file is caught (docs/contact.md#profile-files)", path=where)
    count, count_line = meta["points"]
    if not count.isdigit() or int(count) != len(ys):
        raise InputError(f"the header says {count} points, the file has {len(ys)}: truncated or "
                         "edited?", path=where, line=count_line)
    flange_back = None
    if "flange_back_mm" in meta:
        v, no = meta["flange_back_mm"]
        try:
            flange_back = float(v) * 1e-3
        except ValueError:
            raise InputError(f"flange_back_mm must be a number, got {v!r}", path=where,
                             line=no) from None
    gauge_depth = 0.014
    if "gauge_depth_mm" in meta:
        v, no = meta["gauge_depth_mm"]
        try:
            gauge_depth = float(v) * 1e-3
        except ValueError:
            raise InputError(f"gauge_depth_mm must be a number, got {v!r}", path=where,
                             line=no) from None
        if not 0.0 < gauge_depth < 0.05:
            raise InputError(f"gauge_depth_mm must be between 0 and 50, got {v}", path=where,
                             line=no)
    inclined = False
    if "inclined" in meta:
        inclined = _parse_bool(meta["inclined"][0], where, meta["inclined"][1])
    y = np.asarray(ys) * 1e-3
    z = np.asarray(zs) * 1e-3
    if flange_back is None and file_kind == "wheel":
        flange_back = float(y[0])
    return Profile(name=meta.get("name", (path.stem, 0))[0], kind=file_kind, y=y, z=z,
                   source=meta.get("source", (where, 0))[0], flange_back=flange_back,
                   gauge_depth=gauge_depth, inclined=inclined)


def write_csv_profile(path, name: str, kind: str, y_mm, z_mm, source: str, extra=None) -> None:
    """Write a profile in this package's CSV format."""
    from derail.io import write_csv

    comments = ["derail profile (format: docs/contact.md#profile-files)", f"name: {name}",
                f"kind: {kind}", "units: mm", f"source: {source}"]
    comments += [f"{k}: {v}" for k, v in (extra or {}).items()]
    comments.append(f"points: {len(y_mm)}")
    write_csv(path, ["y_mm", "z_mm"], zip(y_mm, z_mm, strict=True), fmt="%.9f",
              comments=comments)


_SIMPACK_KEYS = ("mirror.y", "mirror.z", "shift.y", "shift.z", "rotate", "units.len.f",
                 "units.ang.f", "inversion", "type")


def read_simpack_profile(path, kind: str | None = None) -> Profile:
    """Read a SIMPACK rail (.prr) or wheel (.prw) profile.

    SIMPACK's z points down and its lateral axis of a wheel profile is mirrored when
    ``mirror.y = 1``. The header's shift, rotation and mirror settings are applied, then z is
    flipped to this package's z-up convention. A .prr is taken as inclined as it stands (the
    Manchester benchmark rail is already canted); pass ``--inclination 0`` for such files.
    """
    path = Path(path)
    where = str(path)
    try:
        text = path.read_text(errors="replace")
    except OSError as exc:
        raise InputError(f"cannot read profile file: {exc.strerror}", path=where) from None
    ext = path.suffix.lower()
    file_kind = {".prr": "rail", ".prw": "wheel"}.get(ext)
    settings: dict[str, float] = {}
    ys, zs, lines = [], [], []
    in_points = False
    seen_begin = seen_end = False
    in_header = False
    for no, raw in enumerate(text.splitlines(), start=1):
        s = raw.split("!", 1)[0].strip()
        if not s:
            continue
        low = s.lower()
        if low.startswith("header.begin"):
            in_header = True
            continue
        if low.startswith("header.end"):
            in_header = False
            continue
        if low.startswith("point.begin"):
            in_points = seen_begin = True
            continue
        if low.startswith("point.end"):
            in_points = False
            seen_end = True
            continue
        if in_points:
            parts = s.split()
            try:
                yv, zv = float(parts[0]), float(parts[1])
            except (ValueError, IndexError):
                raise InputError(f"expected 'y z [weight]' numbers, got {s!r}", path=where,
                                 line=no) from None
            ys.append(yv)
            zs.append(zv)
            lines.append(no)
            continue
        m = re.match(r"([A-Za-z.]+)\s*=\s*([-+0-9.eE]+)", s)
        if m and m.group(1).lower() in _SIMPACK_KEYS:
            key = m.group(1).lower()
            if key == "type" and not in_header:
                continue
            try:
                settings[key] = float(m.group(2))
            except ValueError:
                raise InputError(f"not a number: {s!r}", path=where, line=no) from None
    if not seen_begin:
        raise InputError("no 'point.begin' block: not a SIMPACK profile", path=where)
    if not seen_end:
        raise InputError("file ends inside the point block (no 'point.end'): truncated?",
                         path=where, line=lines[-1] if lines else None)
    if "type" in settings:
        file_kind = "wheel" if settings["type"] == 1 else "rail"
    if file_kind is None:
        raise InputError("cannot tell wheel from rail (header 'type' or .prr/.prw)", path=where)
    if kind is not None and kind != file_kind:
        raise InputError(f"expected a {kind} profile, the file holds a {file_kind}", path=where)
    y = np.asarray(ys, dtype=float)
    z = np.asarray(zs, dtype=float)
    if settings.get("mirror.y", 0.0) == 1.0:
        y = -y
    if settings.get("mirror.z", 0.0) == 1.0:
        z = -z
    y = y + settings.get("shift.y", 0.0)
    z = z + settings.get("shift.z", 0.0)
    rot = settings.get("rotate", 0.0) / settings.get("units.ang.f", 1.0)
    if rot:
        c, s_ = math.cos(rot), math.sin(rot)
        y, z = c * y - s_ * z, s_ * y + c * z
    to_mm = 1000.0 / settings.get("units.len.f", 1000.0)
    y_mm = y * to_mm
    z_mm = -z * to_mm  # SIMPACK z down -> z up
    order = np.argsort(y_mm, kind="stable")
    lines_sorted = [lines[i] for i in order]
    y_mm, z_mm = y_mm[order], z_mm[order]
    validate_points(y_mm, z_mm, file_kind, where, lines_sorted)
    yv = y_mm * 1e-3
    zv = z_mm * 1e-3
    flange_back = float(yv[0]) if file_kind == "wheel" else None
    return Profile(name=path.stem, kind=file_kind, y=yv, z=zv, source=where,
                   flange_back=flange_back, inclined=(file_kind == "rail"))


def builtin_names() -> list[str]:
    from derail.contact.shapes import GENERATORS

    return sorted(GENERATORS)


def profile_label(spec) -> str:
    """A reader's name of a profile: ``JIS 60 kg`` for the built-in ``jis60``, a file's stem
    for a file."""
    from derail.contact.shapes import LABELS

    name = str(spec)
    return LABELS.get(name.lower(), Path(name).stem)


def load_profile(spec, kind: str | None = None) -> Profile:
    """A profile by built-in name (``s1002``, ``uic60``, ``jis60``, ``shinkansen``) or file path
    (``.csv`` in this package's format, SIMPACK ``.prr``/``.prw``)."""
    from derail.contact.shapes import GENERATORS, KINDS

    if isinstance(spec, Profile):
        return spec
    name = str(spec)
    if name.lower() in GENERATORS:
        key = name.lower()
        if kind is not None and KINDS[key] != kind:
            raise InputError(f"'{name}' is a {KINDS[key]} profile, a {kind} profile is needed")
        csv = PROFILE_DIR / f"{key}.csv"
        if csv.exists():
            return read_csv_profile(csv, KINDS[key])
        y_mm, z_mm = GENERATORS[key]()
        flange_back = float(y_mm[0]) * 1e-3 if KINDS[key] == "wheel" else None
        return Profile(name=key, kind=KINDS[key], y=y_mm * 1e-3, z=z_mm * 1e-3,
                       source=f"derail.contact.shapes.{key}", flange_back=flange_back)
    path = Path(name)
    if not path.exists():
        raise InputError(f"no such profile file, and not a built-in name "
                         f"({', '.join(builtin_names())})", path=name)
    ext = path.suffix.lower()
    if ext in (".prr", ".prw"):
        return read_simpack_profile(path, kind)
    return read_csv_profile(path, kind)
