"""A model's creep table: the FASTSIM grid summation tabulated once (``kernels/creep_table.py``).

``solver.creep_forces = "table"`` makes the run loop look each patch's (Tx, Ty) up in it
instead of summing the grid per call. The table depends on the method, the grid and its rule,
and the range of a/b over each branch of the contact tables; it is kept in memory for the
process and on disk beside the contact tables (``DERAIL_CACHE_DIR``), keyed by these and by
the kernels' source, so a sweep, a study's many cars and a new process build it once.
"""

from __future__ import annotations

import functools
import math
import os
from pathlib import Path

import numpy as np

from derail.contact.geometry import cache_dir
from derail.kernels import _cache
from derail.kernels import layout as L
from derail.provenance import digest

#: nodes of the magnitude, the in-plane direction and the spin angle of the creepages: at
#: these the table is within 2 % of mu N of the grid summation (1.96 % over the contact
#: bench's states, 1.25 % over 6,000 random flange states; benchmarks/RESULTS.md, "Creep
#: forces from a table")
RESOLUTION = (97, 25, 65)
#: largest step of ln(a/b) between the nodes of a branch (the flange's a/b from 3.4 to 27 on
#: the default profiles: 6 nodes)
LN_RATIO_STEP = 0.42
#: the creep methods summed per patch whatever solver.creep_forces says (``creep_table``)
UNTABULATED = (L.METHOD_LINEAR, L.METHOD_PAPER)
#: a/b range widened by this share at each end, so that a table's values interpolate inside it
RATIO_MARGIN = 1e-6


def ratio_range(geo: np.ndarray, branch: int) -> tuple[float, float]:
    """(least, largest) a/b = ka/kb over a branch of the kernel's contact tables."""
    ka = geo[branch, L.FIELD_KA]
    kb = geo[branch, L.FIELD_KB]
    ok = np.isfinite(ka) & np.isfinite(kb) & (ka > 0.0) & (kb > 0.0)
    if not ok.any():
        return 1.0, 1.0
    r = ka[ok] / kb[ok]
    return float(r.min()) * (1.0 - RATIO_MARGIN), float(r.max()) * (1.0 + RATIO_MARGIN)


def ratio_nodes(lo: float, hi: float) -> int:
    """Nodes of ln(a/b) from lo to hi: at least 2, at most LN_RATIO_STEP apart."""
    return max(2, int(math.ceil(math.log(hi / lo) / LN_RATIO_STEP)) + 1)


def creep_table(par: np.ndarray, geo: np.ndarray) -> np.ndarray:
    """The creep table of a model (``par``, ``geo``: its kernel parameters and contact
    tables; read only). Empty (each patch's grid summed) for the linear law, which has
    nothing to tabulate, and for the paper's element-wise variant: its traction, clipped
    element by element without memory along the strip, is not smooth enough in the
    creepages for the table (the paper-creep mounting limit at -0.01 rad moved from 4.21
    to 4.50 with one; docs/mounting.md). Empty as well where the kernels run as plain
    Python (NUMBA_DISABLE_JIT=1, a debugging mode): its 1.3 million grid summations would
    take hours there, and the grid summation is the table's reference."""
    method = int(par[L.P_CREEP_METHOD])
    if method in UNTABULATED or os.environ.get("NUMBA_DISABLE_JIT", "0") == "1":
        return np.zeros(0)
    ranges = tuple(ratio_range(geo, br) for br in (L.BRANCH_TREAD, L.BRANCH_FLANGE))
    key = (method, int(par[L.P_NX]), int(par[L.P_NY]), int(par[L.P_GRID_RULE]),
           int(par[L.P_GRID_SLENDER]), *(float(x) for r in ranges for x in r))
    return _table(key)


@functools.lru_cache(maxsize=8)
def _table(key) -> np.ndarray:
    from derail.kernels import creep_table as ct  # here: importing derail loads no Numba

    method, nx, ny, rule, slender, t_lo, t_hi, f_lo, f_hi = key
    path = _cache_path(key)
    if path.exists():
        try:
            tab = np.load(path, allow_pickle=False)
            if tab.ndim == 1 and tab.dtype == np.float64 and _consistent(tab):
                tab.flags.writeable = False
                return tab
        except (OSError, ValueError):
            pass
        path.unlink(missing_ok=True)  # damaged: build it again
    n1, n2, n3 = RESOLUTION
    nr = (ratio_nodes(t_lo, t_hi), ratio_nodes(f_lo, f_hi))
    tab = np.zeros(ct.table_size(n1, n2, n3, nr[0], nr[1]))
    for br, (lo, hi) in enumerate(((t_lo, t_hi), (f_lo, f_hi))):
        ct.build_branch(tab, br, n1, n2, n3, nr[br], lo, hi, nx, ny, rule, slender,
                        ct.marching(method))
    _save(path, tab)
    tab.flags.writeable = False
    return tab


def _consistent(tab: np.ndarray) -> bool:
    """True when a read table's header accounts for its length."""
    from derail.kernels import creep_table as ct

    if tab.size < ct.CT_BRANCHES * ct.CT_HEADER:
        return False
    tread, flange = (tab[b * ct.CT_HEADER:] for b in (0, 1))
    counts = [int(tread[k]) for k in (ct.CT_N1, ct.CT_N2, ct.CT_N3)]
    n = ct.table_size(*counts, int(tread[ct.CT_NR]), int(flange[ct.CT_NR]))
    return (n == tab.size and [int(flange[k]) for k in (ct.CT_N1, ct.CT_N2, ct.CT_N3)] == counts
            and bool(np.isfinite(tab).all()))


def _cache_path(key) -> Path:
    name = digest(repr((key, RESOLUTION, LN_RATIO_STEP, _cache.kernel_digest())), length=24)
    return cache_dir() / f"creep-{name}.npy"


def _save(path: Path, tab: np.ndarray) -> None:
    """Write atomically (a half-written file is never read); a read-only folder is no error."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npy")
        np.save(tmp, tab, allow_pickle=False)
        os.replace(tmp, path)
    except OSError:
        pass
