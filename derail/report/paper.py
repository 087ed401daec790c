"""The paper's studies in one command (``derail paper``, ``python3 tasks.py paper``): every
study of section 6 on the default inputs, our number beside the paper's statement (MODEL
section 13), written to ``OUT/report.md`` with its figures.

Each study is cached in ``OUT/cache`` by a digest of its inputs, the package's code and the data
files it reads: a rerun with nothing changed reads it back, a changed input reruns it, an
interrupted study leaves nothing behind (the cache entry is written after the study has
finished). The limit curves also resume point by point (``derail.studies.curves.limit_curve``).
``quick`` runs every study on a reduced set (fewer attack angles and frequencies, a coarse
tolerance, the Kobe run cut after its strong motion) in about a minute on two cores, for CI;
its numbers are marked as quick in the report and are not the paper comparison.

A comparison is *agree* when our number is within the tolerance the row names (the paper's
values are read off its figures and text: "about 2.0", "near 5.3 s"), *differ* otherwise, and
*no value* where the paper shows a figure but states no number. Every *differ* links the docs
page that explains it.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from derail._data import DATA, DOCS
from derail.errors import InputError
from derail.io import atomic_write, write_text
from derail.provenance import code_digest, digest
from derail.report.paper_studies import (
    DEFAULT_CAR,
    READ_ONLY,
    SAME_FOR_EVERY_CAR,
    STUDIES,
    Row,
    Study,
    band_study,
)


# --------------------------------------------------------------------------- driver
def _inputs(key: str, quick: bool, vehicle: str = DEFAULT_CAR) -> dict:
    """What a study's numbers depend on: its name and size, the car (its file), the package's
    code, every data file (profiles, vehicles, materials, scenarios, records)."""
    from derail.io import named_file
    from derail.provenance import file_digest
    from derail.vehicle.parameters import VEHICLE_DIR

    files = sorted(p for p in DATA.rglob("*") if p.is_file() and p.suffix not in (".py", ".pyc"))
    car = {}
    if vehicle != DEFAULT_CAR:
        car = {"vehicle": vehicle,
               "vehicle file": file_digest(named_file(vehicle, VEHICLE_DIR))}
    return {"study": key, "quick": str(bool(quick)), **car, "package code": code_digest(),
            "data files": digest(*[x for p in files
                                   for x in (str(p.relative_to(DATA)), p.read_bytes())])}


def _store(path: Path, inputs: dict):
    from derail.studies.engine.store import Store

    return Store(path, "paper study", inputs, key=lambda p: p["key"])


def _load(path: Path, inputs: dict):
    """The study cached in ``path``, or None (absent, damaged, or of other inputs)."""
    store = _store(path, inputs)
    try:
        with store:  # taken to read, and given back (its lock file too)
            store.load()
    except InputError:
        return None
    d = store.points.get(inputs["study"])
    if d is None:
        return None
    try:
        d = {**d, "rows": [Row(**r) for r in d["rows"]], "cached": True}
        return Study(**d)
    except (TypeError, KeyError):
        return None


def _save(st: Study, path: Path, inputs: dict) -> None:
    import dataclasses

    _store(path, inputs).add(dataclasses.asdict(st))


def run_report(out, *, quick: bool = False, only=None, progress=None, band=None,
               band_3dof=None, vehicles=(DEFAULT_CAR,), fresh: bool = False) -> dict:
    """Run (or read back) every study, write ``out/report.md``; returns
    {"studies": [Study] (the first car's), "cars": {car: [Study]}, "wall_s": s, "report":
    path}. ``band``, ``band_3dof``: the folders of ``derail uncertainty`` the band study
    reads. ``vehicles``: the cars, each a column of the report (the first's figures in
    ``out``, the others' in ``out/car-NAME``); the studies that do not depend on the car
    (SAME_FOR_EVERY_CAR) run once."""
    from derail.vehicle.parameters import load_vehicle

    out = Path(out)
    names = list(STUDIES) if not only else list(only)
    bad = [n for n in names if n not in STUDIES]
    if bad:
        raise InputError(f"unknown study {bad[0]!r}: choose from {', '.join(STUDIES)}")
    cars = list(dict.fromkeys(vehicles)) or [DEFAULT_CAR]
    for v in cars:
        load_vehicle(v)  # a car that cannot be read stops the report before anything runs
    (out / "cache").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    done = {}
    steps = [(v, n) for i, v in enumerate(cars) for n in names
             if i == 0 or n not in SAME_FOR_EVERY_CAR]
    for k, (v, name) in enumerate(steps):
        folder = out if v == cars[0] else out / f"car-{Path(v).stem}"
        folder.mkdir(parents=True, exist_ok=True)
        done.setdefault(v, []).append(_one(name, folder, quick, v, band, band_3dof, k,
                                           len(steps), progress, fresh))
    if only:  # the report is of every study in the folder: those run before read back
        for i, v in enumerate(cars):
            folder = out if i == 0 else out / f"car-{Path(v).stem}"
            got = {st.key: st for st in done[v]}
            for name in STUDIES:
                if name not in got and name not in READ_ONLY and (
                        i == 0 or name not in SAME_FOR_EVERY_CAR):
                    st = _load(_cache_path(folder, name, quick, v), _inputs(name, quick, v))
                    if st is not None:
                        got[name] = st
            done[v] = [got[k] for k in STUDIES if k in got]
        names = [k for k in STUDIES if any(st.key == k for v in cars for st in done[v])]
    by_car = {v: done[v] if v == cars[0] else _with_shared(done[v], done[cars[0]], names)
              for v in cars}
    wall = time.perf_counter() - t0
    report = out / "report.md"
    missing = [k for k in STUDIES if k not in names]
    write_text(report, render(by_car[cars[0]], quick, wall, out, cars=by_car,
                              missing=missing))
    return {"studies": by_car[cars[0]], "cars": by_car, "wall_s": wall, "report": report}


def _one(name, folder, quick, vehicle, band, band_3dof, k, n, progress,
         fresh=False) -> Study:
    """One study of one car, read from its cache when its inputs are unchanged."""
    if name in READ_ONLY:
        t1 = time.perf_counter()
        st = band_study(folder, quick, band, band_3dof)
        st.wall_s = time.perf_counter() - t1
        if progress is not None:
            progress(k + 1, n, f"{name} read")
        return st
    inputs = _inputs(name, quick, vehicle)
    cache = _cache_path(folder, name, quick, vehicle)
    cache.parent.mkdir(parents=True, exist_ok=True)
    st = None if fresh else _load(cache, inputs)
    if st is None:
        if progress is not None:
            progress(k, n, f"running {name}" + (f" ({vehicle})" if vehicle != DEFAULT_CAR
                                                  else ""))
        t1 = time.perf_counter()
        st = STUDIES[name](folder, quick, vehicle)
        st.wall_s = time.perf_counter() - t1
        _save(st, cache, inputs)
    if progress is not None:
        progress(k + 1, n, f"{name} done")
    return st


def _cache_path(folder, name, quick, vehicle) -> Path:
    """Where a study of these inputs is kept: its name and the digest of its inputs."""
    inputs = _inputs(name, quick, vehicle)
    return Path(folder) / "cache" / f"{name}-{digest(json.dumps(inputs, sort_keys=True))}.h5"


def _with_shared(mine, first, names) -> list:
    """A later car's studies in the report's order, the car-independent ones the first's."""
    own = {st.key: st for st in mine}
    shared = {st.key: st for st in first}
    return [own.get(k) or shared[k] for k in names if k in own or k in shared]


def _ours(r) -> str:
    unit = f" {r.unit}" if r.unit and isinstance(r.ours, float) else ""
    return f"{_fmt(r.ours)}{unit}"


def _fmt(v) -> str:
    if isinstance(v, float):
        return "nan" if not math.isfinite(v) else f"{v:.3g}" if abs(v) < 100 else f"{v:.1f}"
    return str(v)


def docs_link(page: str, out: Path | None = None) -> str:
    """The link from the report in ``out`` to ``page`` ("docs/model.md"): the page, with the
    figures it shows, is copied into ``out``/docs, so that the link holds wherever the
    results folder goes and from an installed wheel (which ships the pages as derail.docs)."""
    import re

    name = Path(page).name
    src = DOCS / name
    if out is None or not src.exists():
        return page
    dst = Path(out) / "docs"
    (dst / "figures").mkdir(parents=True, exist_ok=True)
    text = src.read_text()
    for fig in set(re.findall(r"\(figures/([^)\s]+\.png)\)", text)):
        if (DOCS / "figures" / fig).exists():
            with atomic_write(dst / "figures" / fig, binary=True) as f:
                f.write((DOCS / "figures" / fig).read_bytes())
    write_text(dst / name, text)
    return f"docs/{name}"


def render(studies, quick: bool, wall: float, out: Path | None = None, cars=None,
           missing=()) -> str:
    """The report: the summary table (a column of ours and its verdict per car of ``cars``
    {car: [Study]}), then each study of the first car in full; ``missing``: the studies it
    does not hold (not run on these inputs), said in its head."""
    from derail import __version__
    from derail.vehicle.parameters import car_label

    cars = cars or {DEFAULT_CAR: studies}
    names = list(cars)
    lines = ["# derail reproduces the paper: report", "",
             f"derail {__version__}, code {code_digest()}; "
             + ("**quick variant** (reduced sets, coarse tolerance: a smoke test, not the "
                "paper comparison)" if quick else "full studies on the default inputs") + (
                 f"; without the studies {', '.join(missing)} (not run on these inputs: "
                 "`derail paper` runs them)" if missing else "") + ".",
             "Agree: our number is within the tolerance of the row; differ: it is not (the "
             "linked page explains why); no value: the paper shows a figure but states no "
             "number.", "", "Cars: " + "; ".join(
                 f"`{v}` ({car_label(v)})" for v in names) + ".", "", "## Summary", "",
             "| study | paper's figures | quantity | paper | "
             + " | ".join(f"ours: {Path(v).stem} | verdict" for v in names) + " |",
             "|---|---|---|---|" + "---|---|" * len(names)]
    rows = {v: {(st.key, r.quantity): r for st in cars[v] for r in st.rows} for v in names}
    for st in studies:
        for r in st.rows:
            cells = []
            for v in names:
                q = rows[v].get((st.key, r.quantity))
                cells += ["", ""] if q is None else [_ours(q), q.verdict]
            lines.append(f"| {st.key} | {st.figures_of_paper} | {r.quantity} | {r.paper} | "
                         + " | ".join(cells) + " |")
    if len(names) > 1:
        lines += ["", "Geometry, mounting and the band do not depend on the car's values (the "
                  "profiles; a single wheelset under preset loads; the band is of the first "
                  "car's spans): they are run once. The other cars' figures are in "
                  + ", ".join(f"`car-{Path(v).stem}/`" for v in names[1:]) + "."]
    for st in studies:
        lines += ["", f"## {st.title} ({st.figures_of_paper})", ""]
        lines += ["| quantity | paper | ours | verdict | tolerance |", "|---|---|---|---|---|"]
        for r in st.rows:
            unit = f" {r.unit}" if r.unit and isinstance(r.ours, float) else ""
            lines.append(f"| {r.quantity} | {r.paper} | {_fmt(r.ours)}{unit} | {r.verdict} | "
                         f"{r.note} |")
        if any(r.verdict == "differ" for r in st.rows):
            lines += ["", f"Where we differ, [{st.explained_in}]({docs_link(st.explained_in, out)})"
                          " explains why."]
        lines += [""] + [f"![{f}]({f})" for f in st.figures]
        lines += ["", f"Study wall time: {st.wall_s:.1f} s"
                  + (" (read back from the cache)" if st.cached else "") + "."]
    lines += ["", f"Report wall time: {wall:.1f} s."]
    return "\n".join(lines) + "\n"
