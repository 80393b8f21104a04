"""fileio: atomic writes and file hashes."""

import hashlib

import pytest

from lsopa_cli.fileio import atomic_write, sha256_file


def test_atomic_write_keeps_the_old_file_on_an_error_and_leaves_no_temp_file(make_file):
    target = make_file("out/keep.txt", "old")
    with pytest.raises(RuntimeError):
        with atomic_write(target) as f:
            f.write("half")
            raise RuntimeError("boom")
    assert target.read_text() == "old" and [p.name for p in target.parent.iterdir()] == ["keep.txt"]
    with atomic_write(target, "wb") as f:
        f.write(b"new")
    assert target.read_bytes() == b"new" and len(list(target.parent.iterdir())) == 1


def test_sha256_file_is_the_hash_of_the_bytes(make_file):
    data = b"HIERARCHY\r\n" * 200000      # over the 1 MiB read block
    path = make_file("x.bvh", data)
    assert sha256_file(path) == hashlib.sha256(data).hexdigest()
