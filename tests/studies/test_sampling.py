"""The Latin hypercube over the vehicle's ranged values: stratified, seeded, log-uniform over
wide spans; collapsed ranges give the values themselves."""

import math
import re

import numpy as np

from derail.studies import uncertainty as uq
from derail.vehicle.parameters import VEHICLE_DIR, load_vehicle

GOOD = (VEHICLE_DIR / "shinkansen.toml").read_text()


def _vehicle(tmp_path, text, name="v.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _collapsed(text):
    """Every range of the file set to [value, value]."""
    def one(m):
        return f"value = {m.group(1)}{m.group(2)}range = [{m.group(1)}, {m.group(1)}]"
    return re.sub(r"value = ([0-9.e+-]+)(, .*?)range = \[[^\]]*\]", one, text)


# ------------------------------------------------------------------------ the sample
def test_latin_hypercube_is_stratified_seeded_and_log_where_wide():
    veh = load_vehicle()
    n = 16
    a, b = uq.draw(veh, n, 7), uq.draw(veh, n, 7)
    assert a == b and uq.draw(veh, n, 8) != a
    for k, (lo, hi) in veh.ranges.items():
        v = np.array([s[k] for s in a])
        assert np.all((v >= lo) & (v <= hi))
        u = (np.log(v / lo) / math.log(hi / lo)) if hi > 3 * lo else (v - lo) / (hi - lo)
        # one sample in each of the n strata of the unit interval (Latin hypercube)
        assert sorted(np.floor(u * n).astype(int)) == list(range(n)), k
    assert uq.log_scaled(1e6, 4e6) and not uq.log_scaled(1e5, 3e5)


def test_collapsed_ranges_draw_the_values(tmp_path):
    veh = load_vehicle(_vehicle(tmp_path, _collapsed(GOOD)))
    assert veh.ranges and all(lo == hi for lo, hi in veh.ranges.values())
    for s in uq.draw(veh, 3, 1):
        assert s == {k: veh[k] for k in veh.ranges}
