"""The export stage on stage data: frame counts and where A and B sit in the output rows."""

import numpy as np
import pytest

from lsopa_cli.stages.export import decode_transition, export
from lsopa_cli.transition.gap import transition_frame_count


@pytest.mark.parametrize("kind", ["latents", "poses"])
def test_export_frame_counts(chain, kind):
    clip_a, clip_b, init = chain["clip_a"], chain["clip_b"], chain["init"]
    trans, refit = chain[kind]["transition"], chain[kind]["refit"]
    a, b = clip_a.motion, clip_b.motion
    k = transition_frame_count(5, 30.0, a.fps)
    skeleton, values, fps, counts = export(clip_a, clip_b, init, trans, refit)
    assert counts == {"a": a.n_frames, "transition": k, "b": b.n_frames} and fps == a.fps
    assert values.shape == (a.n_frames + k + b.n_frames, a.channel_values.shape[1])
    np.testing.assert_array_equal(values[: a.n_frames], a.channel_values)     # A passes through as read
    _, only, _, counts = export(clip_a, clip_b, init, trans, refit, transition_only=True)
    assert counts == {"a": 0, "transition": k, "b": 0}
    np.testing.assert_array_equal(only, values[a.n_frames: a.n_frames + k])


def test_decode_transition_starts_on_a(chain):
    a, init, refit = chain["clip_a"].motion, chain["init"], chain["latents"]["refit"]
    rots, pos, _ = decode_transition(init, refit, a.fps, a.root_positions[-1], 0.0, seam="velocity")
    assert len(rots) == transition_frame_count(5, 30.0, a.fps) + 2
    np.testing.assert_allclose(pos[0], a.root_positions[-1], atol=1e-9)

