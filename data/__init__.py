"""The data the package reads (profiles, vehicles, materials, scenarios, records), shipped in
the wheel as ``derail.data``; ``derail._data.DATA`` is its folder."""
