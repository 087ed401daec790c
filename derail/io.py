"""Small I/O helpers shared by the writers and readers."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from derail.errors import InputError


@contextlib.contextmanager
def atomic_hdf5(path):
    """Open a temporary HDF5 file beside ``path`` for writing; rename it over ``path`` only
    when the block finishes, so a reader never sees a half-written file and an interrupted
    write leaves the old file in place."""
    import h5py

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as h:
            yield h
        # mkstemp makes the file private (0600); give it the permissions of any new file
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_toml(path, missing: str) -> dict:
    """A TOML file as a dict, or an InputError naming the file: ``missing`` when it does not
    exist, the parser's message when it is not TOML, the OS's reason when it cannot be read."""
    import tomllib

    try:
        return tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        raise InputError(missing, path=str(path)) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", path=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {getattr(exc, 'strerror', None) or exc}",
                         path=str(path)) from None


def read_lines(path, what: str) -> list[str]:
    """The lines of a text file, or an InputError naming the file."""
    try:
        return Path(path).read_text(errors="replace").splitlines()
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror}", path=str(path)) from None
