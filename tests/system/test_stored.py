"""Stored results are checked against their own runs, cache entries against their digest
(issue 40): a point whose mode, wheel or time was edited, with the digest recomputed, is
refused, not shown; a geometry cache entry that was edited is rebuilt, not used."""


import h5py
import numpy as np


def test_an_edited_geometry_cache_entry_is_rebuilt(tmp_path, monkeypatch):
    from derail.contact.geometry import TrackSetup, contact_tables

    monkeypatch.setenv("DERAIL_CACHE_DIR", str(tmp_path))
    setup = TrackSetup(wheel="s1002", rail="uic60", step=5e-5)
    good = contact_tables(setup)
    (entry,) = tmp_path.glob("geometry-*.h5")
    with h5py.File(entry, "r+") as h:
        h["flange"]["gamma"][...] = h["flange"]["gamma"][()] * 0.5  # an edited table
    again = contact_tables(setup)
    np.testing.assert_array_equal(again.branches["flange"]["gamma"],
                                  good.branches["flange"]["gamma"])
