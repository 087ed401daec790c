"""The Latin hypercube over the vehicle's ranged values: stratified, seeded, log-uniform over
wide spans; collapsed ranges give the values themselves."""

import math

import numpy as np

from derail.studies.uncertainty import sampling
from derail.vehicle.parameters import load_vehicle

from ...vehicle_files import GOOD, collapsed, vehicle_file  # noqa: F401


# ------------------------------------------------------------------------ the sample
def test_latin_hypercube_is_stratified_seeded_and_log_where_wide():
    veh = load_vehicle()
    n = 16
    a, b = sampling.draw(veh, n, 7), sampling.draw(veh, n, 7)
    assert a == b and sampling.draw(veh, n, 8) != a
    for k, (lo, hi) in veh.ranges.items():
        v = np.array([s[k] for s in a])
        assert np.all((v >= lo) & (v <= hi))
        if lo == hi:  # an exact value (geometry of the standard) is not sampled
            assert np.all(v == veh[k]), k
            continue
        u = (np.log(v / lo) / math.log(hi / lo)) if hi > 3 * lo else (v - lo) / (hi - lo)
        # one sample in each of the n strata of the unit interval (Latin hypercube)
        assert sorted(np.floor(u * n).astype(int)) == list(range(n)), k
    assert sampling.log_scaled(1e6, 4e6) and not sampling.log_scaled(1e5, 3e5)


def test_collapsed_ranges_draw_the_values(tmp_path):
    veh = load_vehicle(vehicle_file(tmp_path, collapsed(GOOD)))
    assert veh.ranges and all(lo == hi for lo, hi in veh.ranges.values())
    for s in sampling.draw(veh, 3, 1):
        assert s == {k: veh[k] for k in veh.ranges}
