"""Studies over many runs, by concept; each name has one import path, its defining module:

* ``engine``: the one sweep driver (``engine.driver``), the executor (threads or Dask), the
  store every study resumes from, the limit searches, the typed points and runs, the option
  field checks and the runners that turn a point's amplitude or scale into a run;
* ``curves``: the derailment-limit curve (its options, file and study), the sensitivity of
  its limit to one vehicle value, the containment limits after a derailment;
* ``records``: the critical scale of an earthquake record (options, file, study) and the
  running-safety diagram over a deck's period;
* ``uncertainty``: the Latin-hypercube samples, the study, its band and file;
* ``calibration``: history matching of the vehicle's values against named targets;
* ``analyses``: the vehicle's own analyses, natural modes (with their names) and the
  single-wheelset mounting sweep.
"""
