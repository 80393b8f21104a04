"""Small file helpers: content hashes and all-or-nothing writes."""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
from pathlib import Path


def sha256_file(path: str | os.PathLike) -> str:
    """Hex SHA-256 of a file's bytes (read in 1 MiB blocks, so large files are fine)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ".tmp"):
    """A temp file path next to ``path`` (ending in ``suffix``, for writers that choose the
    format by it); on success it is renamed over ``path``.

    For writers that want a path rather than a file object (h5py). The temp file lives in the
    target's directory so ``os.replace`` is an atomic rename on the same file system. On any
    exception the temp file is removed and ``path`` is left as it was, so a crash or an error
    never leaves a half-written output behind.
    """
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=target.parent or ".")
    os.close(fd)
    try:
        yield tmp
        # mkstemp creates 0600; give the output the permissions an ordinary open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w"):
    """Open a temp file next to ``path``; on success fsync it and rename it over ``path``
    (see atomic_path). Text mode writes ``\\n`` line endings on every platform (deterministic
    bytes)."""
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_write mode must be 'w' or 'wb', got {mode!r}")
    with atomic_path(path) as tmp:
        opener = dict(encoding="utf-8", newline="\n") if mode == "w" else {}
        with open(tmp, mode, **opener) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
