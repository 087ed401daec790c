"""The library's errors name Python parameters (in backticks: ```tol_m```); the command line
says them as its flags (``--tol``)."""

from __future__ import annotations

import re

#: the Python names the library's errors give (in backticks), as this CLI's flags where they
#: are not --the-name-with-dashes
FLAGS = {"tol_m": "--tol", "amp_min_m": "--amp-min", "amp_max_m": "--amp-max",
         "scan_step_m": "--scan-step", "duration_s": "--duration", "fresh=True": "--overwrite",
         "overrides": "--set", "parameters": "--parameter", "periods": "--periods",
         "containment_offset_m": "--offset", "after_derailment_s": "--after",
         "car_phase_deg": "--car-phase"}


def as_flags(text: str) -> str:
    """A library message with its Python parameter names (```tol_m```) as the flags of the
    command line (``--tol``)."""
    return re.sub(r"`([A-Za-z_]+(?:=True)?)`",
                  lambda m: FLAGS.get(m.group(1), "--" + m.group(1).replace("_", "-")), text)
