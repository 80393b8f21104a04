"""The transition group as a LatentTransition or a PoseTransition, and the solve stage."""

import numpy as np
import pytest
from stage_samples import assert_same_group, small_config

from lsopa_cli.errors import InputError
from lsopa_cli.stage_data import LatentTransition, PoseTransition, Transition
from lsopa_cli.stages.solve import solve
from lsopa_cli.transition.gap import transition_frame_count


@pytest.mark.parametrize("kind, cls", [("latents", LatentTransition), ("poses", PoseTransition)])
def test_a_stored_transition_group_round_trips(artifact, kind, cls):
    group = artifact(kind, "transition.h5")["transition"]
    trans = Transition.from_group(group, "x.h5")
    assert type(trans) is cls and trans.kind == kind == group["kind"]
    assert trans.method == ("lsopa" if kind == "latents" else "hermite")
    assert_same_group(trans.to_group(), group)


def test_a_damaged_transition_group_is_named(artifact):
    group = artifact("latents", "transition.h5")["transition"]
    with pytest.raises(InputError, match=r"^x\.h5: damaged artifact: no transition/variance$"):
        Transition.from_group({k: v for k, v in group.items() if k != "variance"}, "x.h5")
    with pytest.raises(InputError, match="transition/kind is 'frames', not latents or poses"):
        Transition.from_group({**group, "kind": "frames"})
    poses = artifact("poses", "transition.h5")["transition"]
    with pytest.raises(InputError, match=r"transition/root_positions has shape \[.*\], expected \[K,3\]"):
        Transition.from_group({**poses, "root_positions": poses["root_positions"][:-1]})


def test_solve_with_a_latent_and_a_pose_method(chain):
    clip_a, clip_b, init, model = (chain[k] for k in ("clip_a", "clip_b", "init", "model"))
    trans = solve(clip_a, clip_b, init, model, small_config("lsopa"))
    assert isinstance(trans, LatentTransition) and trans.method == "lsopa"
    assert trans.latents.shape == (5, model.X.shape[1]) and trans.features.shape == (5, model.Y.shape[1])
    assert trans.residuals.shape == (5, 3) and trans.residuals.max() < 1e-6
    np.testing.assert_array_equal(trans.features, model.gpdm().predict(trans.latents))
    # the path advances from A's last latent to B's first in equal steps (constraint 19)
    a, b = model.X[19], model.X[20]
    along = (trans.latents - a) @ (b - a) / np.sum((b - a) ** 2)
    np.testing.assert_allclose(along, np.arange(1, 6) / 6, atol=1e-6)

    poses = solve(clip_a, clip_b, init, model, small_config("hermite"))
    k = transition_frame_count(5, 30.0, clip_a.motion.fps)
    assert isinstance(poses, PoseTransition) and poses.method == "hermite"
    assert poses.rotations.shape == (k, clip_a.motion.skeleton.n_joints, 3, 3) and poses.root_positions.shape == (k, 3)
