"""The samples' blends, byte for byte: every registered pose method's BVH of
data_samples/walk.bvh -> swing.bvh with the default config has the SHA-256 pinned in
tests/reference/sample_blends.json. The latent methods are not pinned: their L-BFGS fits carry a
last-bit difference of the machine's BLAS kernels into the written digits; they are held by the
same-machine identity tests (tests/test_one_chain.py, tests/test_cli.py) and the regression
figures (tests/evaluation/test_regression.py).

The pin is a regression check, not a correctness one: work that is not meant to change outputs
(speed, tidying) must leave every hash as it is. A change that alters outputs on purpose bumps
the version (CHANGELOG) and rewrites the pins deliberately: `make update-reference`
(`python tests/test_sample_blends.py --update`)."""

import hashlib
import json
import sys
from pathlib import Path


REPO = Path(__file__).resolve().parents[1]
PINS = REPO / "tests" / "reference" / "sample_blends.json"
SAMPLES = REPO / "data_samples"


def blend_hashes(folder: Path) -> dict:
    """{method: SHA-256 of its samples' blend}, every registered pose method, default config."""
    from lsopa_cli.config import load_config
    from lsopa_cli.pipeline import blend, with_method
    from lsopa_cli.transition.methods import TABLE, uses_model

    config = load_config(None)
    out = {}
    for method in sorted(m for m in TABLE if not uses_model(m)):
        path = folder / f"{method}.bvh"
        blend(SAMPLES / "walk.bvh", SAMPLES / "swing.bvh", path, with_method(config, method), quiet=True)
        out[method] = hashlib.sha256(path.read_bytes()).hexdigest()
    return out


def test_every_methods_samples_blend_keeps_its_bytes(tmp_path):
    pins = json.loads(PINS.read_text())
    got = blend_hashes(tmp_path)
    assert sorted(got) == sorted(pins["sha256"]), "a pose method was added or removed: update the pins"
    changed = sorted(m for m in got if got[m] != pins["sha256"][m])
    assert not changed, f"the samples' blend changed for {changed} (on purpose? bump the version, update the pins)"


if __name__ == "__main__" and "--update" in sys.argv:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        hashes = blend_hashes(Path(tmp))
    from lsopa_cli import __version__
    PINS.write_text(json.dumps({"version": __version__, "sha256": hashes}, indent=1, sort_keys=True) + "\n")
    print(f"wrote {PINS}: {len(hashes)} methods")
