"""derail: direct simulation of railway-vehicle derailment on tracks shaken by earthquakes.

The public API is the names of ``__all__`` (docs/api.md), loaded on first use: ``import
derail`` imports neither Numba nor the kernels, and changes nothing of the process (its
environment, loggers, signal handlers): that is the command line's to set.

>>> import derail
>>> "limit_curve" in derail.__all__
True
"""

__version__ = "0.3.0"

#: the public API: each name and the module that defines it
_API = {
    "simulate": "derail.run.simulate",
    "Result": "derail.run.result",
    "read_result": "derail.run.result",
    "load_scenario": "derail.run.scenario",
    "limit_curve": "derail.studies.curves.limit_curve",
    "CurveOptions": "derail.studies.curves.curve_options",
    "read_curve": "derail.studies.curves.curve_file",
    "record_limit": "derail.studies.records.record_limit",
    "RecordOptions": "derail.studies.records.record_options",
    "safety_diagram": "derail.studies.records.safety_diagram",
    "uncertainty": "derail.studies.uncertainty.uncertainty_study",
    "UncertaintyOptions": "derail.studies.uncertainty.uncertainty_options",
    "calibrate": "derail.studies.calibration.calibrate",
    "CalibrationOptions": "derail.studies.calibration.calibration_runs",
    "sensitivity": "derail.studies.curves.sensitivity",
    "natural_modes": "derail.studies.analyses.modes",
    "linear_model": "derail.studies.analyses.modes",
    "creep_force": "derail.contact.creep",
    "contact_tables": "derail.contact.geometry",
    "InputError": "derail.errors",
}

__all__ = list(_API)


def __getattr__(name: str):
    if name in _API:
        import importlib

        value = getattr(importlib.import_module(_API[name]), name)
        globals()[name] = value  # loaded once
        return value
    raise AttributeError(f"module 'derail' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
