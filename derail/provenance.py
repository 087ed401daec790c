"""Every digest derail takes: what a number depends on, written beside it and compared when a
study resumes or a cache is read. One hash (SHA-256, cut to ``length`` hex digits) over
bytes, text, arrays or JSON-able values, in the order given."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from derail.errors import InputError

PACKAGE = Path(__file__).resolve().parent


def _bytes(part) -> bytes:
    if isinstance(part, bytes | bytearray | memoryview):
        return bytes(part)
    if isinstance(part, str):
        return part.encode()
    if hasattr(part, "tobytes") and hasattr(part, "dtype"):  # a numpy array
        import numpy as np

        return np.ascontiguousarray(part).tobytes()
    return json.dumps(part, sort_keys=True, default=str).encode()


def digest(*parts, length: int = 16) -> str:
    """The hex digest of ``parts`` in order (bytes, str, arrays, or JSON-able values), each
    preceded by its length: ("ab",) and ("a", "b") differ, as a file named "a" holding "bc"
    and one named "ab" holding "c" must."""
    h = hashlib.sha256()
    for part in parts:
        b = _bytes(part)
        h.update(len(b).to_bytes(8, "little"))
        h.update(b)
    return h.hexdigest()[:length]


def file_digest(path) -> str:
    """The digest of a file's bytes, or an InputError naming the file."""
    try:
        return digest(Path(path).read_bytes())
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", path=str(path)) from None


def tree_digest(root, pattern: str = "*.py", *, recursive: bool = True) -> str:
    """The digest of every file under ``root`` matching ``pattern``: its path (relative to
    ``root``) and its bytes, in sorted order."""
    root = Path(root)
    files = sorted((root.rglob if recursive else root.glob)(pattern))
    parts = []
    for p in files:
        if p.is_file():
            parts += [str(p.relative_to(root).as_posix()), p.read_bytes()]
    return digest(*parts)


_CODE: list = []


def code_digest() -> str:
    """The digest of the package's source files: a change of code is a change of numbers."""
    if not _CODE:
        _CODE.append(tree_digest(PACKAGE))
    return _CODE[0]


def named_files(node, where: str = "scenario"):
    """Every ``file = ...`` in a scenario dict, with its dotted place."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k == "file" and isinstance(v, str):
                yield where, v
            else:
                yield from named_files(v, f"{where}.{k}")
