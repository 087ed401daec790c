"""The one resumable store of every study: its finished points in an HDF5 file, rewritten whole
and atomically after every point, with what the numbers depend on (``provenance``, digests
of the options, the files and the code). A rerun with the same provenance reads the points
back; a file of other inputs is never resumed nor silently replaced (``fresh`` replaces it),
and the refusal says what differs."""

from __future__ import annotations

import contextlib
import json
import threading
from pathlib import Path

import numpy as np

from derail import __version__
from derail.errors import InputError
from derail.io import acquire_output, atomic_hdf5, output_lock, release_output
from derail.provenance import digest

HINT = "rerun with `fresh=True` to replace it, or give another `out`"



class OtherInputs(InputError):
    """A study's file holds a study of other inputs (or of other code): never resumed, never
    replaced unless asked (``fresh``)."""

class Store:
    """Points of one study (``kind``: "limit curve", "safety diagram", ...) in ``path``.

    ``key(point)`` is a point's place (its frequency, its period and polarity); ``options``
    (a JSON-able dict) is written beside the provenance so that a refusal can name the
    options that changed (``grows``: options a study may extend, such as the frequencies, are
    not named); ``layout(h5file, points)`` adds the study's datasets to each write;
    ``record`` (a ``points.PointRecord`` class) is what the points read back are made into;
    ``verify(point)`` says what is wrong with a point read back (None: it is proven by its
    own runs). Every write stores a digest of the points, checked on reading back.
    ``total``: the points of the whole study (the file says ``complete`` when it has them
    all); ``arrays``: fields of a point kept as datasets by ``layout`` rather than in the
    JSON, which ``reread(path, points)`` puts back into the points read back.
    """

    def __init__(self, path, kind: str, provenance: dict, *, key, options=None, grows=(),
                 layout=None, record=None, verify=None, total=None, arrays=(), reread=None):
        self.path = Path(path)
        self.kind = kind
        self.provenance = dict(provenance)
        self.options = options or {}
        self.grows = tuple(grows)
        self.key = key
        self.layout = layout
        self.record = record
        self.verify = verify
        self.total = total
        self.arrays = tuple(arrays)
        self.reread = reread
        self.points: dict = {}
        self._held = False
        self._lock = threading.Lock()

    @property
    def format(self) -> str:
        """The ``format`` attribute the file carries (``derail`` and its kind)."""
        return f"derail {self.kind}"

    def load(self, fresh: bool = False) -> int:
        """Take the file for this process (``derail.io.acquire_output``: another command on it
        stops at once; ``close`` gives it back), then read back the finished points of the
        same provenance; returns how many."""
        if not self._held:
            acquire_output(self.path)
            self._held = True
        try:
            return self._read_back(fresh)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Give the file back (after the study, also when it failed or was interrupted)."""
        if self._held:
            self._held = False
            release_output(self.path)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _read_back(self, fresh: bool) -> int:
        if fresh or not self.path.exists():
            return 0
        stored = read(self.path, self.kind, hint=HINT)
        changed = [k for k in sorted(set(stored["provenance"]) | set(self.provenance))
                   if stored["provenance"].get(k) != self.provenance.get(k)]
        if changed:
            raise OtherInputs(f"holds a {self.kind} of other inputs "
                             f"({'; '.join(self._what(k, stored) for k in changed)}); {HINT}",
                             path=str(self.path))
        pts = stored["points"]
        if self.reread is not None:
            pts = self.reread(self.path, pts)
        if self.record is not None:
            try:
                pts = [self.record.from_dict(p) for p in pts]
            except (TypeError, ValueError) as exc:
                raise InputError(f"holds points this version cannot read ({exc}); {HINT}",
                                 path=str(self.path)) from None
        if self.verify is not None:
            bad = [w for w in (self.verify(p) for p in pts) if w]
            if bad:
                raise InputError(f"holds points that their own runs do not prove "
                                 f"({'; '.join(bad[:3])}); {HINT}", path=str(self.path))
        self.points = {self.key(p): p for p in pts}
        return len(self.points)

    def _what(self, k: str, stored) -> str:
        if k != "options":
            return f"{k} changed"
        old, now = stored["options"], self.options

        def same(o):
            return (json.dumps(now.get(o), default=str, sort_keys=True)
                    == json.dumps(old.get(o), default=str, sort_keys=True))

        diff = sorted(o for o in set(now) | set(old) if o not in self.grows and not same(o))
        return f"options changed ({', '.join(f'`{o}`' for o in diff) or 'version'})"

    def add(self, point: dict) -> None:
        """Keep a finished point and rewrite the file (thread-safe)."""
        with self._lock:
            self.points[self.key(point)] = point
            self.write()

    def sorted_points(self) -> list:
        """The points, sorted by their place."""
        return [self.points[k] for k in sorted(self.points)]

    def write(self) -> None:
        """The file written whole (the points, the study's datasets, the provenance),
        atomically."""
        pts = self.sorted_points()
        # a loaded store holds its file already (and its points may come from worker threads,
        # which are the study's own); a store written whole takes it for the write
        held = contextlib.nullcontext() if self._held else output_lock(self.path)
        with held, atomic_hdf5(self.path) as h:
            h.attrs["format"] = self.format
            h.attrs["derail_version"] = __version__
            h.attrs["provenance"] = json.dumps(self.provenance)
            h.attrs["options"] = json.dumps(self.options, default=str)
            text = json.dumps([_plain(p, self.arrays) for p in pts], default=float)
            h.attrs["points"] = text
            h.attrs["points_digest"] = digest(text)
            if self.total is not None:
                h.attrs["complete"] = np.int8(len(pts) >= self.total)
            if self.layout is not None:
                self.layout(h, pts)


def read(path, kind: str, hint: str = "") -> dict:
    """{"points", "options", "provenance"} of a store file of ``kind``, or an InputError
    naming the file (missing, another kind, damaged)."""
    import os

    import h5py

    if not isinstance(path, str | os.PathLike):
        raise InputError(f"`path` must be a file path, got {path!r}")
    path = Path(path)
    tail = f"; {hint}" if hint else ""
    label = kind.replace(" ", "-")  # "no such limit-curve file"
    if not path.exists():
        raise InputError(f"no such {label} file", path=str(path))
    try:
        with h5py.File(path, "r") as h:
            fmt = h.attrs.get("format")
            attrs = {k: h.attrs.get(k) for k in ("points", "options", "provenance",
                                                  "points_digest")}
    except OSError as exc:
        raise InputError(f"cannot read this {label} file ({type(exc).__name__}: damaged or "
                         f"truncated?){tail}", path=str(path)) from None
    if fmt != f"derail {kind}":
        raise InputError(f"not a derail {label} file{tail}", path=str(path))
    if attrs["points_digest"] is not None and digest(attrs["points"] or "") != attrs[
            "points_digest"]:
        raise InputError(f"its points do not match their stored digest (edited or "
                         f"damaged){tail}", path=str(path))
    try:
        return {"points": json.loads(attrs["points"]),
                "options": json.loads(attrs["options"] or "{}"),
                "provenance": json.loads(attrs["provenance"] or "{}")}
    except (TypeError, ValueError) as exc:
        raise InputError(f"cannot read this {label} file ({type(exc).__name__}: damaged or "
                         f"truncated?){tail}", path=str(path)) from None


def complete(path, kind: str) -> bool:
    """True when ``path`` is a store of ``kind`` that holds every point of its study (a
    finished study, not an interrupted one)."""
    import h5py

    path = Path(path)
    if not path.exists():
        return False
    try:
        with h5py.File(path, "r") as h:
            return h.attrs.get("format") == f"derail {kind}" and bool(h.attrs.get("complete"))
    except OSError:
        return False


def _plain(point, arrays=()):
    """A point as plain JSON values (a record as its dict), without the fields ``arrays``."""
    d = point.to_dict() if hasattr(point, "to_dict") else point
    return {k: v for k, v in d.items() if k not in arrays} if arrays else d
