"""The init group as InitData, and the init stage that makes it from two Clips."""

import numpy as np
import pytest
from stage_samples import assert_same_group, small_config

from lsopa_cli.errors import InputError
from lsopa_cli.features import FeatureSpec, standardise
from lsopa_cli.skeleton import Motion, Skeleton
from lsopa_cli.stage_data import Clip, InitData
from lsopa_cli.stages.init import init


def test_a_stored_init_group_round_trips(artifact):
    group = artifact("latents", "init.h5")["init"]
    data = InitData.from_group(group, "x.h5")
    assert isinstance(data.spec, FeatureSpec) and data.spec.keep.dtype == bool
    assert data.n_a == 20 and data.pca_explained_variance is not None
    assert_same_group(data.to_group(), group)


def test_a_damaged_init_group_is_named(artifact):
    group = artifact("latents", "init.h5")["init"]
    with pytest.raises(InputError, match=r"^x\.h5: damaged artifact: no init/X0$"):
        InitData.from_group({k: v for k, v in group.items() if k != "X0"}, "x.h5")
    with pytest.raises(InputError, match="damaged artifact: init/starts has dtype float64"):
        InitData.from_group({**group, "starts": np.zeros(2)})
    with pytest.raises(InputError, match=r"init/spec/mean has shape"):
        InitData.from_group({**group, "spec": {**group["spec"], "mean": group["spec"]["mean"][:-1]}})


def test_init_on_two_clips(chain):
    config = small_config()
    a, b = chain["clip_a"], chain["clip_b"]
    data = init(a, b, config)
    n, q = 40, config["init"]["q"]
    assert data.Y.shape[0] == data.raw.shape[0] == n and data.X0.shape == (n, q)
    np.testing.assert_array_equal(data.starts, [0, 20])
    assert data.starts.dtype == np.int64 and data.model_fps == 30.0
    np.testing.assert_array_equal(standardise(data.raw, data.spec), data.Y)
    # B's skeleton must match A's: a clip with a joint fewer is refused, naming B's source
    m = b.motion
    sk = Skeleton(m.skeleton.names[:-1], m.skeleton.parents[:-1], m.skeleton.offsets[:-1],
                  m.skeleton.channels[:-1], {}, m.skeleton.unit_cm)
    short = Clip(Motion(sk, m.rotations[:, :-1], m.root_positions, m.fps), b.provenance)
    with pytest.raises(InputError, match="different skeletons") as err:
        init(a, short, config)
    assert err.value.path == b.provenance["source_path"]
