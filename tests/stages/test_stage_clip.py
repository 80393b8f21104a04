"""The clip group as a Clip, and the ingest stage that makes one."""

import numpy as np
import pytest
from stage_samples import SAMPLES, assert_same_group, small_config

from lsopa_cli.errors import InputError
from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.skeleton import Motion
from lsopa_cli.stage_data import Clip
from lsopa_cli.stages.ingest import ingest


@pytest.mark.parametrize("file, name", [("a.h5", "clip"), ("init.h5", "clip_a"), ("refit.h5", "clip_b")])
def test_a_stored_clip_group_round_trips(artifact, file, name):
    group = artifact("latents", file)[name]
    clip = Clip.from_group(group, "x.h5", name)
    assert isinstance(clip.motion, Motion) and clip.motion.rotations.shape == group["rotations"].shape
    assert clip.provenance["source_path"].endswith(".bvh") and clip.where == clip.provenance["source_path"]
    assert_same_group(clip.to_group(), group)
    assert_same_group(Clip.from_group(clip.to_group()).to_group(), group)


def test_a_damaged_clip_group_is_named(artifact):
    group = artifact("latents", "a.h5")["clip"]
    with pytest.raises(InputError, match=r"^x\.h5: damaged artifact: no clip_a/rotations$"):
        Clip.from_group({k: v for k, v in group.items() if k != "rotations"}, "x.h5", "clip_a")
    with pytest.raises(InputError, match=r"damaged artifact: clip/offsets has shape \[1\]"):
        Clip.from_group({**group, "offsets": np.zeros(1)})
    with pytest.raises(InputError, match="clip/parents is not a hierarchy"):
        Clip.from_group({**group, "parents": group["parents"][::-1].copy()})


def test_ingest_gives_the_clip_and_its_inputs():
    clip, inputs = ingest(str(SAMPLES / "walk.bvh"), small_config(), frames="10:110")
    assert isinstance(clip, Clip)
    raw = read_bvh(SAMPLES / "walk.bvh")
    assert clip.motion.n_frames == 100 and clip.provenance["first_frame"] == 10
    np.testing.assert_array_equal(clip.motion.channel_values, raw.channel_values[10:110])
    assert inputs == [(clip.provenance["source_path"], clip.provenance["source_sha256"])]
