"""Small file helpers: content hashes and all-or-nothing writes."""

from __future__ import annotations

import contextlib
import errno
import glob
import hashlib
import json
import os
import stat
import tempfile
import time
from pathlib import Path

from .errors import InputError


def sha256_file(path: str | os.PathLike) -> str:
    """Hex SHA-256 of a file's bytes (read in 1 MiB blocks, so large files are fine)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


BOM = b"\xef\xbb\xbf"


def read_text(path: str | os.PathLike, what: str = "file") -> tuple[str, bool]:
    """(text, had_bom) of a text input: UTF-8 (bytes that are not become U+FFFD, which the
    parsers then reject by line), a leading byte-order mark dropped. Anything that cannot be read
    (a folder, a symbolic-link loop, a missing file, no permission) is one clean InputError."""
    check_input(path, what)
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise InputError(f"cannot read {what}: {e.strerror or e}", os.fsdecode(path)) from None
    bom = data.startswith(BOM)
    return data[len(BOM) if bom else 0:].decode("utf-8", errors="replace"), bom


def display_path(path: str | os.PathLike) -> str:
    """A path as storable, printable text: bytes of a non-UTF-8 file name (which Python keeps as
    lone surrogates) become backslash escapes such as ``\\xe9``."""
    return os.fsencode(path).decode("utf-8", errors="backslashreplace")


def check_input(path: str | os.PathLike, what: str = "input") -> None:
    """A clean InputError unless `path` is a readable regular file (or a link to one)."""
    name = os.fsdecode(path)
    try:
        st = os.stat(path)
    except OSError as e:
        why = {errno.ENOENT: "does not exist (no such file)", errno.ELOOP: "is a symbolic link loop",
               errno.ENAMETOOLONG: "has a name that is too long"}.get(e.errno, e.strerror or str(e))
        raise InputError(f"{what} {why}", name) from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{what} is a folder, not a file", name)
    if not stat.S_ISREG(st.st_mode):
        # A FIFO blocks the reader forever, /dev/zero never ends: lsopa reads regular files only.
        raise InputError(f"{what} is not a regular file (a device, FIFO or socket)", name)
    if not os.access(path, os.R_OK):
        raise InputError(f"{what} is not readable (permission denied)", name)


def check_clip_frames(n_frames: int, fps: float | None, path, line: int | None = None) -> None:
    """InputError with the figures if a clip holds more than LIMITS.clip_frames frames: called by
    the readers as soon as they know the count (a BVH's header), before the motion is parsed."""
    from .limits import LIMITS

    if n_frames > LIMITS.clip_frames:
        length = f" ({n_frames / fps / 60:,.1f} min at {fps:g} fps)" if fps else ""
        raise InputError(f"the clip has {n_frames:,} frames{length}; lsopa handles at most "
                         f"{LIMITS.clip_frames:,} (its stages hold every frame in memory): cut it with "
                         "--frames START:END or split the file", os.fsdecode(path), line)


def read_bounded(path: str | os.PathLike, limit: int, what: str = "file") -> bytes:
    """The bytes of a regular file of at most `limit` bytes; a FIFO, a device, a folder or a
    longer file is one clean InputError, raised before it can block or fill the memory. The
    file is opened without blocking and checked again on the open descriptor, so a path swapped
    for a FIFO after the first check cannot block either."""
    check_input(path, what)
    name = os.fsdecode(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as e:
        raise InputError(f"cannot read {what}: {e.strerror or e}", name) from None
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())
        if not stat.S_ISREG(st.st_mode):
            raise InputError(f"{what} is not a regular file (a device, FIFO or socket)", name)
        if st.st_size > limit:
            raise InputError(f"{what} is {st.st_size:,} bytes, over the {limit:,}-byte limit for a {what}", name)
        data = fh.read(limit + 1)
    if len(data) > limit:    # grew while we read it
        raise InputError(f"{what} is over the {limit:,}-byte limit for a {what}", name)
    return data


def check_output(path: str | os.PathLike) -> None:
    """A clean InputError unless `path` can be written as a new or replaced regular file: its
    folder exists, and it is not a folder or a device, FIFO or socket (which an atomic rename
    would replace with a regular file)."""
    name = os.fsdecode(path)
    parent = Path(path).parent
    if not parent.is_dir():
        raise InputError(f"cannot write here: folder '{parent}' does not exist", name)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    except OSError as e:
        raise InputError(f"cannot write here: {e.strerror or e}", name) from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError("the output is a folder; give a file name", name)
    if not stat.S_ISREG(st.st_mode):
        raise InputError("the output is not a regular file (a device, FIFO or socket); lsopa writes "
                         "files only and will not replace it", name)


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """Whether two paths name the same file (links followed; a loop or a missing file compares
    by its resolved name)."""
    return os.path.realpath(a) == os.path.realpath(b)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ".tmp"):
    """A temp file path next to ``path`` (ending in ``suffix``, for writers that choose the
    format by it); on success it is renamed over ``path``.

    For writers that want a path rather than a file object (h5py). The temp file lives in the
    target's directory so ``os.replace`` is an atomic rename on the same file system. On any
    exception the temp file is removed and ``path`` is left as it was, so a crash or an error
    never leaves a half-written output behind; after a successful write, temp files that a
    killed writer left next to ``path`` are removed (``_remove_stale``).
    """
    target = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=target.parent or ".")
    except OSError as e:     # a read-only folder: name the output, not the temp file
        raise OSError(e.errno, e.strerror, str(target)) from None
    os.close(fd)
    try:
        yield tmp
        # mkstemp creates 0600; give the output the permissions an ordinary open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException as e:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(e, OSError) and e.filename == tmp:   # a full disk while writing the temp file
            raise OSError(e.errno, e.strerror, str(target)) from None
        raise
    _remove_stale(target, suffix)


STALE_S = 300.0   # a temp file of ours this old next to an output is a killed writer's


def _remove_stale(target: Path, suffix: str) -> None:
    """Remove the temp files a killed writer (kill -9, power loss) left next to `target`: ours
    by name (``.NAME.XXXXXXXX<suffix>``, as mkstemp makes them) and older than STALE_S, so a
    writer still at work on the same output keeps its own."""
    now = time.time()
    for old in target.parent.glob(f".{glob.escape(target.name)}.*{glob.escape(suffix)}"):
        with contextlib.suppress(OSError):
            if now - old.stat().st_mtime > STALE_S and old.is_file():
                old.unlink()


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


def write_json(path: str | os.PathLike, obj) -> None:
    """`obj` as JSON, atomically (keys sorted, one-space indent, a final newline: the same
    bytes for the same content)."""
    with atomic_write(path) as fh:
        json.dump(obj, fh, indent=1, sort_keys=True)
        fh.write("\n")
