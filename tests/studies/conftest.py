"""The record limit of the Kobe record at polarity +1, computed once for the record studies'
tests."""

import pytest

from derail.run.scenario import SCENARIO_DIR
from derail.studies.records.record_limit import record_limit
from derail.studies.records.record_options import RecordOptions

RECORDS = SCENARIO_DIR.parent / "records" / "kobe_kjma_rsn1106"
NS = RECORDS / "RSN1106_KOBE_KJM000.AT2"
# the strong motion and the derailment (about 8.4 s) lie in the first 9 s
FAST = dict(duration_s=9.0, tol=0.05, scale_max=2.0)


@pytest.fixture(scope="session")
def plus_limit():
    return record_limit(RecordOptions(str(NS), **FAST), polarities=(1,))["points"][0]
