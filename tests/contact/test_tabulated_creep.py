"""A model's creep table (contact/tabulated_creep.py): built once, kept on disk, rebuilt when
damaged, empty where nothing is tabulated, and what a run evaluates its creep forces by."""

import numpy as np
import pytest

from derail.contact import tabulated_creep as tc
from derail.errors import InputError
from derail.kernels import creep_table as ct
from derail.kernels import layout as L


@pytest.fixture(scope="module")
def model():
    from derail.run.assembly import build_model
    from derail.run.scenario import load_scenario

    return build_model(load_scenario("artificial_wave", {"solver.creep_forces": "table"}))


def test_a_model_by_the_table_holds_both_branches(model):
    """solver.creep_forces = "table": a table of both branches over the a/b of the model's
    own contact tables."""
    tab = model.ctab
    assert tab.size > ct.CT_BRANCHES * ct.CT_HEADER and not tab.flags.writeable
    for br in (L.BRANCH_TREAD, L.BRANCH_FLANGE):
        lo, hi = tc.ratio_range(model.geo, br)
        h = br * ct.CT_HEADER
        r0, dr, nr = tab[h + ct.CT_R0], tab[h + ct.CT_DR], int(tab[h + ct.CT_NR])
        assert np.exp(r0) == pytest.approx(lo) and np.exp(r0 + (nr - 1) * dr) == pytest.approx(hi)
        assert (int(tab[h + ct.CT_N1]), int(tab[h + ct.CT_N2]), int(tab[h + ct.CT_N3])) == \
            tc.RESOLUTION


def test_the_default_run_looks_its_creep_forces_up():
    """The default scenario's runs use the table; the golden curve is the table's."""
    from derail.run.scenario import DEFAULTS

    assert DEFAULTS["solver"]["creep_forces"] == "table"


def test_the_grid_summation_stays_an_option():
    """solver.creep_forces = "grid" gives a model without a table (each patch summed over
    its grid, the reference); a misspelt choice is refused by name."""
    from derail.run.assembly import build_model
    from derail.run.scenario import load_scenario

    sc = load_scenario("artificial_wave", overrides={"solver.creep_forces": "grid"})
    assert build_model(sc).ctab.size == 0
    with pytest.raises(InputError, match="solver.creep_forces"):
        load_scenario("artificial_wave", overrides={"solver.creep_forces": "tabel"})


@pytest.mark.parametrize("method", [L.METHOD_LINEAR, L.METHOD_PAPER])
def test_the_linear_law_and_the_paper_variant_are_summed_per_patch(model, method):
    """Nothing to tabulate in the linear law; the paper's element-wise variant is not smooth
    enough for the table: both are summed per patch."""
    par = model.par.copy()
    par[L.P_CREEP_METHOD] = method
    assert tc.creep_table(par, model.geo).size == 0


def test_a_table_is_built_once_and_read_back(model, tmp_path, monkeypatch):
    """A new process reads the table from the cache folder: the same values; a damaged file
    is built again, not read."""
    monkeypatch.setenv("DERAIL_CACHE_DIR", str(tmp_path))
    tc._table.cache_clear()
    first = tc.creep_table(model.par, model.geo)
    files = list(tmp_path.glob("creep-*.npy"))
    assert len(files) == 1 and not list(tmp_path.glob("*.tmp*"))
    tc._table.cache_clear()  # as a new process
    again = tc.creep_table(model.par, model.geo)
    assert np.array_equal(first, again)
    files[0].write_bytes(b"not a table")
    tc._table.cache_clear()
    rebuilt = tc.creep_table(model.par, model.geo)
    assert np.array_equal(first, rebuilt)
    assert np.load(files[0]).size == first.size
    tc._table.cache_clear()


def test_without_the_jit_a_model_sums_its_patches(model, monkeypatch):
    """NUMBA_DISABLE_JIT=1 (plain-Python kernels): no table is built (hours in plain Python);
    the grid summation, the table's reference, is used."""
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")
    assert tc.creep_table(model.par, model.geo).size == 0


def test_ratio_nodes_keep_their_step():
    """ln(a/b) nodes at most LN_RATIO_STEP apart, at least two (a branch of one a/b)."""
    assert tc.ratio_nodes(0.8, 0.8) == 2
    n = tc.ratio_nodes(3.4, 26.6)
    assert np.log(26.6 / 3.4) / (n - 1) <= tc.LN_RATIO_STEP
    assert np.log(26.6 / 3.4) / (n - 2) > tc.LN_RATIO_STEP


def test_at_a_run_s_states_the_table_gives_the_grid_s_forces_within_its_error():
    """At every 50th state of the bundled artificial-wave run (2 s, tread and flange contact)
    each wheel's lateral creep force by the table is within 0.025 mu N of the grid
    summation's (the table's bound per patch is 0.02 mu N; the normal force it balances moves
    with it)."""
    from dataclasses import replace

    from derail.run.assembly import evaluate, static_equilibrium
    from derail.run.scenario import load_scenario
    from derail.run.simulate import simulate

    sc = load_scenario("artificial_wave", {"solver.creep_forces": "grid"})
    run = simulate(sc, duration_s=2.0)
    from derail.run.assembly import build_model

    grid = static_equilibrium(build_model(sc))
    tab = replace(grid, ctab=tc.creep_table(grid.par, grid.geo))
    mu = grid.par[L.P_MU]
    flange = 0
    for k in range(0, len(run.time), 50):
        t, y = float(run.time[k]), run.state[k]
        wg = evaluate(grid, y, t)[1]
        wt = evaluate(tab, y, t)[1]
        n = wg[:, L.W_NT] + wg[:, L.W_NF]
        assert np.all(np.abs(wt[:, L.W_T] - wg[:, L.W_T]) <= 0.025 * mu * n + 1e-6)
        flange += int((wg[:, L.W_PF] > 0.0).sum())
    assert flange > 0  # flange contact among the states compared
