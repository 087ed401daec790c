"""The vehicle file's format, written: a vehicle file as ``load_vehicle`` reads it, with some
values moved (the calibration's inferred cars). Reading is ``parameters.load_vehicle``."""

from __future__ import annotations

import json
import math
from pathlib import Path

from derail.errors import InputError
from derail.io import named_file, read_toml, write_text


def toml_value(v) -> str:
    """A value of a vehicle file in TOML: text, a bool, an int, a float (its shortest exact
    form) or a list of them; anything else (a NaN, an infinity, a table) is not a value of
    the format."""
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a TOML basic string
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float) and math.isfinite(v):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise InputError(f"a vehicle file holds text, numbers and lists of them, got {v!r}")


def write_vehicle(src, values: dict, path: Path, name: str, note: str,
                  targets: str = "its targets") -> Path:
    """The vehicle file of ``src`` (a bundled car's name or a file) with ``values``: each
    value that moved takes the new value and a source saying it was inferred from
    ``targets`` (the header says how: ``note``), beside its original source; its range stays
    the span it was inferred within. Written whole or not at all (``io.write_text``)."""
    from derail.vehicle.parameters import VEHICLE_DIR

    p = named_file(src, VEHICLE_DIR)
    doc = read_toml(p, "no such vehicle file")
    lines = [f"# INFERRED car: {note}.", f"# Written by `derail calibrate` from {p.name}; "
             "the values that moved say so in their source. Not the representative car.", ""]
    for sec, body in doc.items():
        lines.append(f"[{sec}]")
        for k, v in body.items():
            if sec == "meta":
                v = {"name": name, "description": f"INFERRED by derail calibrate: {note}"}.get(
                    k, v)
                lines.append(f"{k} = {toml_value(v)}")
                continue
            full = f"{sec}.{k}"
            e = dict(v)
            if full in values and values[full] != e["value"]:
                e["source"] = (f"inferred by `derail calibrate` from {targets}: was "
                               f"{e['value']:g} ({e['source']})")
                e["value"] = float(values[full])
            lines.append(f"{k} = {{ " + ", ".join(f"{a} = {toml_value(b)}"
                                                   for a, b in e.items()) + " }")
        lines.append("")
    write_text(path, "\n".join(lines))
    return Path(path)
