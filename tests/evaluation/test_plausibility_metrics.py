"""Plausibility figures of transitions, on constructed motions whose answers are known by hand."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lsopa_cli.evaluation import animator, metrics


def test_penetration_is_the_deepest_foot_point_below_the_floor():
    p = np.full((5, 2, 2, 3), 10.0)   # foot points [F, legs, (ankle, toe), 3], 10 cm up
    p[2, 1, 1, 1] = -2.0              # one toe at -2 cm in frame 2
    assert metrics.penetration_cm(p, floor=0.0) == pytest.approx(2.0)
    assert metrics.penetration_cm(p, floor=5.0) == pytest.approx(7.0)
    assert metrics.penetration_cm(p[:2], floor=0.0) == 0.0            # never below: 0, not -10
    assert metrics.penetration_cm(np.zeros((5, 0, 2, 3)), floor=0.0) == 0.0


def test_speed_ratio_of_fastest_joints():
    f = np.arange(10.0)
    span = np.zeros((10, 2, 3))
    span[:, 1, 0] = 3.0 * f           # 3 cm per frame
    span[:, 0, 2] = 0.5 * f
    ref = np.zeros((10, 2, 3))
    ref[:, 0, 1] = 1.0 * f            # 1 cm per frame
    assert metrics.speed_ratio(span, ref, fps=30) == pytest.approx(3.0)
    assert metrics.speed_ratio(ref, span, fps=120) == pytest.approx(1 / 3)
    # a diagonal 3-4-5 step: the 3-D speed counts, not a coordinate
    diag = np.zeros((2, 1, 3))
    diag[1, 0] = [3.0, 0.0, 4.0]
    assert metrics.speed_ratio(diag, ref, fps=60) == pytest.approx(5.0)


def _tone(n_frames, cycles, amplitude=1.0, offset=0.0):
    t = np.arange(n_frames)
    return offset + amplitude * np.sin(2 * np.pi * cycles * t / n_frames)


def test_npss_zero_for_the_same_spectrum():
    rng = np.random.default_rng(3)
    truth = rng.normal(size=(24, 5, 3))
    assert metrics.npss(truth, truth) == pytest.approx(0.0, abs=1e-12)
    # amplitudes do not matter (normalised spectra), nor does the phase: a circular shift keeps |rfft|
    assert metrics.npss(truth, 3.0 * truth) == pytest.approx(0.0, abs=1e-12)
    tone = _tone(32, 4)[:, None]
    shifted = np.roll(tone, 5, axis=0)          # same |rfft|, other phase
    assert metrics.npss(tone, shifted) == pytest.approx(0.0, abs=1e-12)


def test_npss_of_pure_tones_is_their_bin_distance():
    # sin with a whole number of cycles c over the window is all power in rfft bin c, so the
    # normalised spectra are unit masses at bins a and b; their cumulative sums differ by 1 on
    # the |a - b| bins between them: EMD = |a - b|.
    n = 32
    for a, b in [(1, 3), (2, 7), (5, 4)]:
        got = metrics.npss(_tone(n, a)[:, None], _tone(n, b)[:, None])
        assert got == pytest.approx(abs(a - b))
        # one feature: the weight is 1 whichever is the truth, so symmetric
        assert metrics.npss(_tone(n, b)[:, None], _tone(n, a)[:, None]) == pytest.approx(got)
    # a constant (all power at bin 0) against a tone in bin 3
    assert metrics.npss(np.full((n, 1), 2.0), _tone(n, 3)[:, None]) == pytest.approx(3.0)


def test_npss_weights_features_by_the_truths_power():
    # feature 0: truth tone in bin 1 (amplitude 1), estimate in bin 3 -> EMD 2
    # feature 1: truth tone in bin 2 (amplitude 2), estimate the same -> EMD 0
    # power goes with amplitude^2 -> weights 1/5 and 4/5 -> NPSS = 2/5
    n = 32
    truth = np.stack([_tone(n, 1), _tone(n, 2, amplitude=2.0)], axis=1)
    est = np.stack([_tone(n, 3), _tone(n, 2, amplitude=2.0)], axis=1)
    assert metrics.npss(truth, est) == pytest.approx(0.4)
    # the weights come from the truth only: a louder estimate feature changes nothing ...
    est_loud = est.copy()
    est_loud[:, 0] *= 10
    assert metrics.npss(truth, est_loud) == pytest.approx(0.4)
    # ... but scaling the truth's does: weights 100/104 and 4/104
    truth_loud = truth.copy()
    truth_loud[:, 0] *= 10
    assert metrics.npss(truth_loud, est) == pytest.approx(2 * 100 / 104)
    # [K, J, 3] input is flattened to features: the same numbers in a joint layout
    assert metrics.npss(truth.reshape(n, 1, 2), est.reshape(n, 1, 2)) == pytest.approx(0.4)


def test_npss_shape_mismatch_and_zero_power():
    with pytest.raises(ValueError):
        metrics.npss(np.zeros((8, 2, 3)), np.zeros((9, 2, 3)))
    # an all-zero truth: equal weights, zero spectrum = mass at bin 0; against a constant -> 0
    assert metrics.npss(np.zeros((8, 1)), np.ones((8, 1))) == pytest.approx(0.0)
    assert metrics.npss(np.zeros((16, 1)), _tone(16, 2)[:, None]) == pytest.approx(2.0)


def test_foot_skating_counts_points_low_at_both_ends_of_a_step():
    # a point slides 2 cm a frame on the ground, then lifts from frame 4 on
    foot = np.zeros((6, 2, 3))
    foot[:, 0, 0] = np.arange(6) * 2.0
    foot[4:, 0, 1] = 20.0
    foot[:, 1, 1] = 50.0                         # a second point that never touches down
    assert metrics.foot_skating(foot, ground=0.0) == pytest.approx(2.0)
    # the contact height: 20 cm up counts with a 25 cm threshold -> all 5 steps
    assert metrics.foot_skating(foot[:, :1], 0.0, contact_cm=25.0) == pytest.approx(2.0)
    assert metrics.foot_skating(foot[:, 1:], 0.0) == 0.0
    # per-point planted heights: the second point stands 50 cm up, so it is in contact (and still):
    # 3 steps of 2 cm and 5 of 0
    assert metrics.foot_skating(foot, 0.0, clearance=np.array([0.0, 50.0])) == pytest.approx(6.0 / 8.0)
    contacts = metrics.foot_contacts(foot, [0, 1], 0.0)
    assert contacts.shape == (6, 2)
    assert contacts[:, 0].tolist() == [True] * 4 + [False] * 2 and not contacts[:, 1].any()


def test_lowest_foot_median():
    p = np.zeros((5, 2, 3))
    p[:, 0, 1] = [1.0, 2.0, 3.0, 4.0, -40.0]     # one frame sinks: the median ignores it
    p[:, 1, 1] = [5.0, 0.5, 5.0, 5.0, 5.0]
    # per-frame lowest of the two points: 1, 0.5, 3, 4, -40 -> median 1
    assert metrics.lowest_foot_median(p) == pytest.approx(1.0)
    assert np.isnan(metrics.lowest_foot_median(np.zeros((5, 0, 3))))


def test_root_planar_speed_max_ignores_height():
    root = np.zeros((4, 3))
    root[:, 0] = [0.0, 3.0, 6.0, 7.0]
    root[:, 2] = [0.0, 4.0, 8.0, 8.0]           # 5 cm, 5 cm, 1 cm planar steps
    root[:, 1] = [0.0, 100.0, 0.0, 100.0]       # big vertical jumps: not counted
    assert metrics.root_planar_speed_max(root, fps=30) == pytest.approx(150.0)
    assert metrics.root_planar_speed_max(root[:1], fps=30) == 0.0


def test_total_turning_deg():
    deg = np.radians
    # 0 -> 90 -> 45 : 90 + 45 = 135
    assert metrics.total_turning_deg(deg([0.0, 90.0, 45.0])) == pytest.approx(135.0)
    # across the +-180 seam: 170 -> -170 is 20 degrees the short way, then back 20
    assert metrics.total_turning_deg(deg([170.0, -170.0, 170.0])) == pytest.approx(40.0)
    # a full steady circle in 36 steps of 10 degrees, given wrapped like arctan2 returns it
    circle = np.arctan2(np.sin(deg(np.arange(37) * 10.0)), np.cos(deg(np.arange(37) * 10.0)))
    assert metrics.total_turning_deg(circle) == pytest.approx(360.0)
    assert metrics.total_turning_deg(np.array([1.0])) == 0.0


def _blend_positions(n_a=60, n_t=30, n_b=60):
    """Root (joint 0) at 90 cm walking +X at 1 cm/frame, a foot (joint 1) planted on y = 0
    under it in A and B; in the transition the foot slides 2 cm/frame and dips 3 cm."""
    n = n_a + n_t + n_b
    p = np.zeros((n, 2, 3))
    p[:, 0, 0] = np.arange(n, dtype=float)
    p[:, 0, 1] = 90.0
    p[:n_a, 1, 0] = 10.0
    p[n_a + n_t:, 1, 0] = 10.0 + 2.0 * (n_t + 1)
    p[n_a: n_a + n_t, 1, 0] = 10.0 + 2.0 * np.arange(1, n_t + 1)
    p[n_a: n_a + n_t, 1, 1] = -3.0
    return p, n_a, n_a + n_t


def test_plausibility_on_a_constructed_blend():
    p, t0, t1 = _blend_positions()
    headings = np.zeros(len(p))
    headings[t0:t1] = np.radians(np.linspace(0, 60, t1 - t0))   # turns 60 degrees and back at B
    feet = np.repeat(p[:, None, 1:2], 2, axis=2)       # [F, 1 leg, (ankle, toe), 3]: both the foot
    frame = replace(animator.MEASURES, facing_s=1 / 30.0)          # facing = the heading itself
    f = metrics.plausibility(p, headings, t0, t1, feet, fps=30.0, height_cm=150.0, window_s=1.0,
                             params=frame)
    assert f["clips_skate_cm"] == pytest.approx(0.0)
    # span: A's last frame, 30 transition frames, B's first; the foot moves 2 cm every step and is
    # in contact (within 3 cm of the ground, at -3 cm strictly below 0 + 3) throughout. Both clips'
    # ground (level and floor) is y = 0: their feet stand there.
    assert f["skate_cm"] == pytest.approx(2.0)
    assert f["penetration_pct"] == pytest.approx(3.0 / 150.0 * 100)
    # fastest joint: the foot's 3-D step into the transition, sqrt(2^2 + 3^2) cm per frame, over
    # the root's 1 cm per frame in the clips
    assert f["speed_ratio"] == pytest.approx(np.hypot(2.0, 3.0))
    assert f["foot_level_pct"] == pytest.approx(2.0)            # median -3 cm vs the clips' 0
    assert f["root_speed_ratio"] == pytest.approx(1.0)
    assert f["turning_deg"] == pytest.approx(120.0, abs=1e-6)   # 60 up in the transition, 60 back
    assert f["required_turning_deg"] == pytest.approx(0.0)


def test_turning_counts_where_the_body_faces_not_the_sway_of_each_stride():
    # 6 s at 30 fps, judged on the middle 4 s (a transition between two clips): the hips sway
    # +-8 degrees once a second (a stride) about a heading that turns 90 degrees from 2 s to
    # 4 s. Frame by frame the heading turns over 150 degrees (32 of sway in each second without
    # the turn, more where the sway outruns it); averaged over a stride, 90.
    fps, n = 30.0, 180
    t = np.arange(n) / fps
    turn = np.radians(90.0) * np.clip((t - 2.0) / 2.0, 0.0, 1.0)
    h = turn + np.radians(8.0) * np.sin(2 * np.pi * t)
    mid = slice(30, 150)
    assert metrics.total_turning_deg(h[mid]) > 150.0
    assert metrics.total_turning_deg(metrics.facing(h, fps, 1.0)[mid]) == pytest.approx(90.0, abs=1.0)
    # no sway: the facing turns what the heading turns; a straight walk's sway: nothing
    assert metrics.total_turning_deg(metrics.facing(turn, fps, 1.0)[mid]) == pytest.approx(90.0, abs=1e-6)
    assert metrics.total_turning_deg(metrics.facing(h - turn, fps, 1.0)[mid]) < 1.0


def test_figure_height_and_max_joint_speed():
    rest = np.array([[0.0, 95.0, 0.0], [0.0, 170.0, 3.0], [10.0, 2.0, 0.0]])
    assert metrics.figure_height_cm(rest) == pytest.approx(168.0)
    p = np.zeros((3, 2, 3))
    p[1, 1] = [0.0, 0.0, 2.0]
    assert metrics.max_joint_speed(p, fps=50) == pytest.approx(100.0)
    assert metrics.max_joint_speed(p[:1], fps=50) == 0.0
