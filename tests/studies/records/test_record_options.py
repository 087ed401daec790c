"""The record studies' options: flags are booleans, a bundled record's name is its file,
the old name of the run length warns."""

import pytest

from derail.errors import InputError


def test_record_options_flags_are_booleans():
    from derail.studies.records.record_options import RecordOptions

    with pytest.raises(InputError, match="guard"):
        RecordOptions("kobe-ns", guard="no").validated()
