"""Small I/O helpers shared by the writers and readers."""

from __future__ import annotations

import contextlib
import os
import tempfile
import threading
from pathlib import Path

from derail.errors import InputError, OutputError


@contextlib.contextmanager
def atomic_hdf5(path):
    """An HDF5 file to fill in the block, written to ``path`` only when the block finishes:
    HDF5 builds it in memory, then its bytes go through ``atomic_write``. HDF5 itself never
    writes to the disk, so a refused write cannot leave it in a broken state."""
    import io

    import h5py

    buf = io.BytesIO()
    with h5py.File(buf, "w") as h:
        yield h
    with atomic_write(path, binary=True) as f:
        f.write(buf.getbuffer())


def resolved(path) -> Path:
    """``path`` with its links followed; a link that leads back to itself (a loop) is an
    InputError naming it, not the RuntimeError of pathlib."""
    try:
        return Path(path).resolve()
    except RuntimeError:
        raise InputError("is a symbolic link that leads back to itself (a loop): give "
                         "another path", path=str(path)) from None


def target_of(path) -> Path:
    """Where a write to ``path`` lands: through a symbolic link to its target (a link is
    never replaced by a regular file while its target keeps the old data)."""
    path = Path(path)
    return resolved(path) if path.is_symlink() else path


@contextlib.contextmanager
def atomic_write(path, binary: bool = False):
    """The one writer of every file the package writes: a file object on a temporary file
    beside ``path`` (through a link, beside its target), renamed over it only when the block
    finishes. A reader never sees a half-written file; an interrupted block or a failed write
    (full disk, file-size limit: an ``OutputError`` naming the file and the cause) leaves
    the old file in place and no temporary file."""
    path = target_of(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"newline": ""})) \
                as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        # mkstemp makes the file private (0600); give it the permissions of any new file
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        reason = write_failure(exc)
        if reason is not None:
            raise OutputError(f"cannot write: {reason}; the previous file (if any) is kept",
                              path=str(path)) from None
        raise


def write_text(path, text: str) -> None:
    """``text`` into ``path`` through ``atomic_write``."""
    with atomic_write(path) as f:
        f.write(text)


def write_csv(path, header, rows, *, fmt: str | None = None, comments=()) -> None:
    """The one table writer of the package: ``comments`` (lines written after "# "), the
    ``header`` (None: none) and ``rows`` (sequences of values, or a 2-D array) through the
    standard ``csv`` module into ``path`` (``atomic_write``), one line per row. ``fmt``
    formats every value ("%.9e"); without it, values are written as given (formatted
    already where a format matters)."""
    import csv

    with atomic_write(path) as f:
        for line in comments:
            f.write(f"# {line}\n")
        w = csv.writer(f, lineterminator="\n")
        if header is not None:
            w.writerow(header)
        if fmt is None:
            w.writerows(rows)
        else:
            w.writerows([fmt % v for v in row] for row in rows)


def write_failure(exc: BaseException) -> str | None:
    """The cause, when ``exc`` is a failed write (a full disk, a file-size limit, an I/O
    error, a quota) from the OS or from HDF5 (which reports the errno in its message)."""
    import errno as _errno
    import re

    if isinstance(exc, OSError) and exc.errno in (_errno.ENOSPC, _errno.EFBIG, _errno.EIO,
                                                  _errno.EDQUOT, _errno.EROFS):
        return exc.strerror or os.strerror(exc.errno)
    if isinstance(exc, OSError | RuntimeError):
        m = re.search(r"errno = (\d+), error message = '([^']*)'", str(exc))
        if m:
            return f"{m.group(2)} (errno {m.group(1)})"
        if "write failed" in str(exc) or "Can't write data" in str(exc):
            return "the file system refused the write"
    return None


def named_file(spec, folder, suffix: str = ".toml") -> Path:
    """The one rule of an input given by name or path: a path that exists, else the bundled
    ``folder/NAME{suffix}`` of a name without a suffix, else the path as given (its reader
    then says it is missing)."""
    path = Path(str(spec))
    if not path.exists() and not path.suffix:
        return Path(folder) / f"{spec}{suffix}"
    return path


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
    except RecursionError:
        raise InputError("nested too deeply to read (tables and arrays a few levels deep "
                         "are expected)", path=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {getattr(exc, 'strerror', None) or exc}",
                         path=str(path)) from None


def read_lines(path, what: str) -> list[str]:
    """The lines of a text file, or an InputError naming the file."""
    try:
        return Path(path).read_text(errors="replace").splitlines()
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror}", path=str(path)) from None


# ------------------------------------------------------------------ one writer per output
_HELD: dict = {}  # resolved output path -> [lock descriptor, depth, folders made]
_HELD_GUARD = threading.Lock()


def _lock_path(path: Path) -> Path:
    return path.with_name(path.name + ".lock")


def _holder(lock: Path) -> str:
    try:
        pid = lock.read_text().strip()
    except OSError:
        pid = ""
    return f" (pid {pid})" if pid.isdigit() else ""


def acquire_output(path) -> None:
    """Take ``path`` for this process: an advisory lock (flock) on ``PATH.lock`` beside it,
    held until ``release_output``. Another derail command holding it stops this one at once;
    a lock whose process died is free (the kernel drops it with the process). Temporary files
    a killed writer left beside ``path`` are removed. Re-entrant within the thread that holds
    it (a command, then its study's store); another thread of the same process is refused as
    another process is (two studies on one output in one program would each keep only its
    own points)."""
    import fcntl

    path = Path(path)
    key = str(resolved(path))
    with _HELD_GUARD:
        if key in _HELD:
            if _HELD[key][3] != threading.get_ident():
                raise InputError("is in use by another study of this program (another "
                                 "thread); wait for it to finish, or give another output",
                                 path=str(path))
            _HELD[key][1] += 1
            return
        made = []  # folders made for the lock: removed again if the command writes nothing
        for d in reversed([path.parent, *path.parent.parents]):
            if d.exists() and not d.is_dir():
                _remove_empty(made)
                raise InputError(f"{d} is a file, not a folder: give an output path in a "
                                 "folder", path=str(path))
            if not d.exists():
                d.mkdir()
                made.append(d)
        lock = _lock_path(path)
        while True:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                _remove_empty(made)
                raise InputError(f"is in use by another derail command{_holder(lock)}; wait "
                                 "for it to finish, or give another `out`",
                                 path=str(path)) from None
            try:  # the file may have been removed and made anew while we waited for it
                same = os.fstat(fd).st_ino == os.stat(lock).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, str(os.getpid()).encode())
        for stale in path.parent.glob(path.name + ".*.tmp"):  # a killed writer's
            stale.unlink(missing_ok=True)
        _HELD[key] = [fd, 1, made, threading.get_ident()]


def release_output(path) -> None:
    """Give ``path`` back (the last release removes the lock file)."""
    key = str(resolved(path))
    with _HELD_GUARD:
        held = _HELD.get(key)
        if held is None:
            return
        held[1] -= 1
        if held[1] > 0:
            return
        del _HELD[key]
        _lock_path(Path(path)).unlink(missing_ok=True)
        os.close(held[0])  # closing the descriptor drops the lock
        _remove_empty(held[2])


def _remove_empty(folders) -> None:
    for d in reversed(folders):
        try:
            d.rmdir()
        except OSError:  # not empty: the command wrote something there
            break


@contextlib.contextmanager
def output_lock(path):
    """``acquire_output`` for the block."""
    acquire_output(path)
    try:
        yield Path(path)
    finally:
        release_output(path)


# ------------------------------------------------------------------ labelled HDF5 columns
def hdf5_axis(group, name: str, values, units: str, long_name: str):
    """A dimension scale ``name`` in ``group`` (text values as UTF-8 strings), so that
    xarray and netCDF readers see a named dimension instead of a phony one."""
    d = _hdf5_data(group, name, values)
    d.attrs["units"] = units
    d.attrs["long_name"] = long_name
    d.make_scale(name)
    return d


def hdf5_column(group, name: str, values, axis, units: str, long_name: str, **attrs):
    """A 1-D dataset along ``axis`` (a scale from ``hdf5_axis``) with its units and
    long_name (text values as UTF-8 strings)."""
    d = _hdf5_data(group, name, values)
    d.attrs["units"] = units
    d.attrs["long_name"] = long_name
    for k, v in attrs.items():
        d.attrs[k] = v
    d.dims[0].attach_scale(axis)
    return d


def _hdf5_data(group, name, values):
    import h5py
    import numpy as np

    values = list(values) if not hasattr(values, "dtype") else values
    if len(values) and isinstance(values[0], str):
        return group.create_dataset(name, data=np.array(values, dtype=object),
                                    dtype=h5py.string_dtype())
    return group.create_dataset(name, data=np.asarray(values))
