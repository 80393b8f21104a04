"""The export stage on stage data: frame counts and where A and B sit in the output rows."""

import numpy as np
import pytest

from stage_samples import small_config

from lsopa_cli.stages.export import decode_transition, export
from lsopa_cli.transition.gap import transition_frame_count


@pytest.mark.parametrize("kind", ["latents", "poses"])
def test_export_frame_counts(chain, kind):
    clip_a, clip_b, init = chain["clip_a"], chain["clip_b"], chain["init"]
    trans, refit = chain[kind]["transition"], chain[kind]["refit"]
    a, b = clip_a.motion, clip_b.motion
    k = transition_frame_count(5, 30.0, a.fps)
    frames = export(clip_a, clip_b, init, trans, refit, small_config())
    values = frames.channel_values()
    assert frames.counts == {"a": a.n_frames, "transition": k, "b": b.n_frames} and frames.fps == a.fps
    assert values.shape == (a.n_frames + k + b.n_frames, a.channel_values.shape[1])
    np.testing.assert_array_equal(values[: a.n_frames], a.channel_values)     # A passes through as read
    np.testing.assert_array_equal(frames.channel_values(transition_only=True), values[a.n_frames: a.n_frames + k])


def test_decode_transition_starts_on_a(chain):
    a, init, refit = chain["clip_a"].motion, chain["init"], chain["latents"]["refit"]
    rots, pos, _ = decode_transition(init, refit, a.fps, a.root_positions[-1], 0.0, seam="velocity")
    assert len(rots) == transition_frame_count(5, 30.0, a.fps) + 2
    np.testing.assert_allclose(pos[0], a.root_positions[-1], atol=1e-9)



def test_decoded_root_turns_along_the_given_headings_and_lands_on_b(chain):
    from lsopa_cli.motion_ops import heading

    a, init, refit = chain["clip_a"].motion, chain["init"], chain["latents"]["refit"]
    k = transition_frame_count(5, 30.0, a.fps)
    psi_a = float(heading(a.rotations[-1, 0]))
    rule = psi_a + np.radians(30.0) * np.linspace(0.0, 1.0, k + 2) ** 2     # some smooth 30 degree turn
    b_pos = a.root_positions[-1] + [50.0, 0.0, 20.0]
    rots, pos, psi = decode_transition(init, refit, a.fps, a.root_positions[-1], psi_a, b_position=b_pos,
                                       b_heading=rule[-1], seam="velocity", headings=rule)
    np.testing.assert_allclose(psi, rule, atol=1e-12)
    # The root's heading is the rule's, up to the small yaw the decoded body tilt itself carries.
    np.testing.assert_allclose([heading(r) for r in rots[:, 0]], np.angle(np.exp(1j * rule)), atol=0.01)
    np.testing.assert_allclose(pos[-1], b_pos, atol=1e-9)
    np.testing.assert_allclose(pos[0], a.root_positions[-1], atol=1e-9)


def test_seam_correction_meets_both_ends_and_their_rates():
    from lsopa_cli.stages.export import seam_correction

    s = np.linspace(0, 1, 201)
    decoded = np.stack([np.sin(3 * s), s**2], axis=1)
    end_a, end_b = np.array([0.5, -1.0]), np.array([2.0, 3.0])
    rate_a, rate_b = np.array([1.0, 0.0]), np.array([-2.0, 4.0])
    linear = decoded + seam_correction(s, decoded, end_a, end_b)
    np.testing.assert_allclose(linear[[0, -1]], [end_a, end_b])
    matched = decoded + seam_correction(s, decoded, end_a, end_b, rate_a, rate_b)
    np.testing.assert_allclose(matched[[0, -1]], [end_a, end_b])
    ds = s[1] - s[0]
    np.testing.assert_allclose((matched[1] - matched[0]) / ds, rate_a, atol=0.05)
    np.testing.assert_allclose((matched[-1] - matched[-2]) / ds, rate_b, atol=0.05)
