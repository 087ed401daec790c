"""Vehicle files for tests: the default car's text, a copy written under tmp_path, and every
range collapsed to its value."""

import re

from derail.vehicle.parameters import VEHICLE_DIR

GOOD = (VEHICLE_DIR / "shinkansen.toml").read_text()


def vehicle_file(tmp_path, text, name="v.toml"):
    """``text`` written as the vehicle file ``tmp_path/name``."""
    p = tmp_path / name
    p.write_text(text)
    return p


def collapsed(text):
    """Every range of the file set to [value, value]."""
    def one(m):
        return f"value = {m.group(1)}{m.group(2)}range = [{m.group(1)}, {m.group(1)}]"
    return re.sub(r"value = ([0-9.e+-]+)(, .*?)range = \[[^\]]*\]", one, text)
