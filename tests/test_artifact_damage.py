"""Damaged, edited and hollow artifacts are named as damaged before any maths: one clean line,
exit 2, no output. Every case starts from a real refit artifact of the samples."""

import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from lsopa_cli.artifacts import content_sha256, read_artifact
from lsopa_cli.cli import main

SAMPLES = Path(__file__).resolve().parents[1] / "data_samples"


@pytest.fixture(scope="module")
def refit_file(capped_blend):
    """A latent method's refit artifact of the samples (the shared capped-fit blend, conftest)."""
    return capped_blend / "refit.h5"


def _export_fails(tmp_path, art, *why):
    out = tmp_path / "o.bvh"
    for command in (["export", str(art), "-o", str(out)], ["inspect", str(art)]):
        r = CliRunner().invoke(main, command)
        lines = [l for l in r.output.splitlines() if l.strip()]
        assert r.exit_code == 2 and len(lines) == 1 and lines[0].startswith("lsopa: error: "), r.output
        assert "Traceback" not in r.output
        for w in why:
            assert w in lines[0], lines[0]
    assert not out.exists()


def _copy(refit_file, tmp_path, name="d.h5"):
    target = tmp_path / name
    shutil.copy(refit_file, target)
    return target


def test_the_undamaged_artifact_reads(refit_file):
    assert read_artifact(refit_file, "refit", "export").schema == "lsopa.refit"


def test_an_edited_value_breaks_the_checksum(refit_file, tmp_path):
    art = _copy(refit_file, tmp_path)
    with h5py.File(art, "r+") as fh:
        fh["refit/mean"][0] = np.nan
    _export_fails(tmp_path, art, "damaged artifact", "checksum")


def test_flipped_bytes_and_truncation_are_damage(refit_file, tmp_path):
    data = bytearray(refit_file.read_bytes())
    rng = np.random.default_rng(0)
    for k in range(8):
        flipped = bytearray(data)
        for i in rng.integers(0, len(data), 20):
            flipped[i] ^= 0xFF
        art = tmp_path / f"f{k}.h5"
        art.write_bytes(bytes(flipped))
        _export_fails(tmp_path, art)
    cut = tmp_path / "cut.h5"
    cut.write_bytes(bytes(data[: len(data) // 2]))
    _export_fails(tmp_path, cut)


def _rehash(art):
    """Recompute the checksum after an edit, as a hand-made (hollow) artifact would have it."""
    from lsopa_cli.artifacts import _read_group, _plain

    with h5py.File(art, "r+") as fh:
        meta = {k: _plain(v) for k, v in fh.attrs.items()}
        groups = {name: _read_group(fh[name]) for name in fh}
        fh.attrs["content_sha256"] = content_sha256(meta, groups)


def test_hollow_artifacts_with_a_valid_checksum_fail_on_their_layout(refit_file, tmp_path):
    edits = {
        "offsets": (lambda fh: (fh["clip_a"].pop("offsets"), fh["clip_a"].create_dataset("offsets", data=np.zeros(1))),
                    "clip_a/offsets has shape [1]"),
        "nan": (lambda fh: fh["refit/mean"].__setitem__(0, np.nan), "refit/mean holds NaN"),
        "missing": (lambda fh: fh["model"].pop("alpha"), "no model/alpha"),
        "dtype": (lambda fh: (fh["init"].pop("starts"), fh["init"].create_dataset("starts", data=np.zeros(2))),
                  "init/starts has dtype float64"),
    }
    for name, (edit, why) in edits.items():
        art = _copy(refit_file, tmp_path, f"{name}.h5")
        with h5py.File(art, "r+") as fh:
            edit(fh)
        _rehash(art)
        _export_fails(tmp_path, art, "damaged artifact", why)


def test_a_string_schema_version_is_a_clean_error(refit_file, tmp_path):
    art = _copy(refit_file, tmp_path)
    with h5py.File(art, "r+") as fh:
        fh.attrs["schema_version"] = "two"
    _export_fails(tmp_path, art, "schema version")
