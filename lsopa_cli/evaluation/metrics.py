"""Error figures of a transition against the frames that were cut out (all lengths in cm).

Er (the paper's eq. 23): per frame, the mean over the M joints of the 3-D distance between the
true and the estimated joint position.
"""

from __future__ import annotations

import numpy as np

from ..skeleton import foot_joints  # noqa: F401  (part of this module's vocabulary)


def er_per_frame(truth: np.ndarray, estimate: np.ndarray) -> np.ndarray:
    """[K] mean joint distance per frame of global positions [K, J, 3]."""
    return np.linalg.norm(truth - estimate, axis=2).mean(axis=1)


def er_root_relative(truth: np.ndarray, estimate: np.ndarray) -> np.ndarray:
    """[K] Er with each frame's root subtracted: the pose error without the trajectory's."""
    return er_per_frame(truth - truth[:, :1], estimate - estimate[:, :1])


def rotation_error_deg(truth_rot: np.ndarray, est_rot: np.ndarray) -> np.ndarray:
    """[K] mean geodesic angle (degrees) between true and estimated local joint rotations."""
    rel = np.swapaxes(truth_rot, -1, -2) @ est_rot
    cos = (np.trace(rel, axis1=-2, axis2=-1) - 1) / 2
    return np.degrees(np.arccos(np.clip(cos, -1, 1))).mean(axis=1)


def mean_acceleration(positions: np.ndarray) -> float:
    """Mean joint acceleration magnitude (cm per frame^2) of positions [F, J, 3]."""
    return float(np.linalg.norm(np.diff(positions, n=2, axis=0), axis=2).mean())


def smoothness_ratio(truth_span: np.ndarray, est_span: np.ndarray) -> float:
    """Mean acceleration of the estimate over the truth's, both including A's last and B's first
    frame (so a jump at a seam counts): 1 = as smooth as the real motion, > 1 = jerkier."""
    return mean_acceleration(est_span) / max(mean_acceleration(truth_span), 1e-12)


def foot_skating(positions: np.ndarray, feet: list[int], ground: float, contact_cm: float = 3.0) -> float:
    """Mean horizontal slide (cm per frame) of feet while in ground contact (within contact_cm of
    the take's ground level, at both ends of the step). 0 when no foot touches the ground."""
    if not feet:
        return 0.0
    p = positions[:, feet]
    low = p[..., 1] < ground + contact_cm
    contact = low[1:] & low[:-1]
    slide = np.linalg.norm(np.diff(p[..., [0, 2]], axis=0), axis=2)
    return float(slide[contact].mean()) if contact.any() else 0.0


# --- Plausibility figures (global joint positions in cm, [F, J, 3], +Y up) -------------------------
# These need no ground truth, so they also apply to long transitions where nothing was cut out.


def penetration_cm(positions: np.ndarray, feet: list[int], ground: float) -> float:
    """How far (cm, >= 0) the deepest foot joint of any frame goes below the ground height
    `ground`; 0 when no foot joint is ever below it (or `feet` is empty)."""
    if not feet or len(positions) == 0:
        return 0.0
    return float(max(0.0, ground - positions[:, feet, 1].min()))


def speed_ratio(span: np.ndarray, reference: np.ndarray, fps: float) -> float:
    """Largest joint speed in `span` over the largest in `reference` (both [F, J, 3], F >= 2).

    A joint's speed between consecutive frames is ``|p[f+1] - p[f]| * fps`` (cm/s); the maximum is
    taken over all frames and joints of each sequence. 1 = the span never moves faster than the
    reference's fastest joint; > 1 = it does. The reference maximum is floored at 1e-12 (as in
    :func:`smoothness_ratio`), so a still reference gives a huge ratio rather than a division by 0.
    """
    return max_joint_speed(span, fps) / max(max_joint_speed(reference, fps), 1e-12)


def max_joint_speed(positions: np.ndarray, fps: float) -> float:
    """Largest joint speed (cm/s) between consecutive frames of [F, J, 3]; 0 under two frames."""
    if len(positions) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(positions, axis=0), axis=-1).max()) * fps


def npss(truth: np.ndarray, estimate: np.ndarray) -> float:
    """Normalised power-spectrum similarity (NPSS) of an estimated gap against the true one.

    The measure of Gopalakrishnan et al. (2019), "A Neural Temporal Model for Human Motion
    Prediction", as used for motion in-betweening on LaFAN1 by Harvey et al. (2020). Here it is
    taken on joint positions: ``truth`` and ``estimate`` are [K, J, 3] (or already [K, D]) and every
    joint coordinate d is one feature, a signal over the K frames. Definition:

    1. power spectrum of each feature over time: ``P[k, d] = |rfft(x[:, d])[k]|**2`` for the
       ``K // 2 + 1`` non-negative frequencies k (the k = 0 term, the feature's mean, included;
       nothing is subtracted or windowed);
    2. normalised to a distribution over frequency: ``p[k, d] = P[k, d] / sum_k P[k, d]`` (a
       feature whose power is all zero gets all its mass at k = 0, the limit of a vanishing
       constant);
    3. earth mover's distance per feature between the two 1-D distributions, with unit spacing
       between neighbouring frequency bins: ``emd[d] = sum_k |C_est[k, d] - C_truth[k, d]|`` with
       ``C = cumsum_k p``;
    4. the average of ``emd[d]`` weighted by each feature's share of the truth's total power,
       ``w[d] = sum_k P_truth[k, d] / sum_{k, d} P_truth[k, d]`` (equal weights if the truth has no
       power at all).

    0 = every feature has the same spectral shape as the truth's (amplitudes do not matter: the
    spectra are normalised). A pure tone in bin a against one in bin b scores |a - b|. Not
    symmetric in general: the weights come from the truth.
    """
    truth = np.asarray(truth, dtype=float)
    estimate = np.asarray(estimate, dtype=float)
    if truth.shape != estimate.shape:
        raise ValueError(f"npss: shapes differ, {truth.shape} vs {estimate.shape}")
    t = truth.reshape(len(truth), -1)
    e = estimate.reshape(len(estimate), -1)

    def spectrum(x):
        power = np.abs(np.fft.rfft(x, axis=0)) ** 2           # [K//2+1, D]
        total = power.sum(axis=0)                              # [D]
        dist = np.zeros_like(power)
        dist[0] = 1.0                                          # all mass at k = 0 where total == 0
        nz = total > 0
        dist[:, nz] = power[:, nz] / total[nz]
        return dist, total

    p_t, power_t = spectrum(t)
    p_e, _ = spectrum(e)
    emd = np.abs(np.cumsum(p_e, axis=0) - np.cumsum(p_t, axis=0)).sum(axis=0)   # [D]
    all_power = power_t.sum()
    weights = power_t / all_power if all_power > 0 else np.full(len(power_t), 1.0 / len(power_t))
    return float((weights * emd).sum())


def foot_contacts(positions: np.ndarray, feet: list[int], ground: float, height_cm: float = 3.0) -> np.ndarray:
    """[F, len(feet)] bool: each foot joint within `height_cm` of the ground height in each frame
    (strictly below ``ground + height_cm``, the rule of :func:`foot_skating`)."""
    return positions[:, feet, 1] < ground + height_cm


def foot_skate_contact(positions: np.ndarray, feet: list[int], ground: float, fps: float,
                       height_cm: float = 3.0, per_second: bool = False) -> float:
    """Mean horizontal foot speed while in ground contact: cm per frame (cm/s if `per_second`).

    Same semantics as :func:`foot_skating` with ``contact_cm=height_cm``: a foot joint is in
    contact over a frame step when it is within `height_cm` of `ground` at both ends of the step
    (:func:`foot_contacts`); the horizontal (XZ) displacement over such steps is averaged over all
    of them and all foot joints. 0 when no foot is ever in contact. `fps` is only used to turn
    the figure into cm/s (``per_second=True``), which compares clips of different frame rates.
    """
    if not fps > 0:
        raise ValueError(f"fps must be positive, got {fps}")
    per_frame = foot_skating(positions, feet, ground, contact_cm=height_cm)
    return per_frame * fps if per_second else per_frame


def lowest_foot_median(positions: np.ndarray, feet: list[int]) -> float:
    """Median over frames of the lowest foot joint's height (cm) in each frame: the level the
    feet actually stand on, robust to a few frames that sink or jump. NaN if `feet` is empty."""
    if not feet or len(positions) == 0:
        return float("nan")
    return float(np.median(positions[:, feet, 1].min(axis=1)))


def root_planar_speed_max(root_positions_cm: np.ndarray, fps: float) -> float:
    """Largest horizontal (XZ) root speed (cm/s) between consecutive frames of [F, 3]
    positions; 0 for fewer than two frames."""
    if len(root_positions_cm) < 2:
        return 0.0
    step = np.diff(np.asarray(root_positions_cm, dtype=float)[:, [0, 2]], axis=0)
    return float(np.linalg.norm(step, axis=1).max()) * fps


def total_turning_deg(headings: np.ndarray) -> float:
    """Total turning (degrees) of a heading sequence [F] in radians (e.g.
    :func:`lsopa_cli.motion_ops.heading`): the sum of |differences| of the unwrapped angles, so
    turning left then back right both count, and a step across +-180 degrees counts as the short
    way round."""
    h = np.unwrap(np.asarray(headings, dtype=float))
    return float(np.degrees(np.abs(np.diff(h)).sum())) if len(h) > 1 else 0.0


def figure_height_cm(rest_positions_cm: np.ndarray) -> float:
    """Height (cm) of a figure from its rest-pose joint positions [J, 3]: top joint minus bottom."""
    y = np.asarray(rest_positions_cm, dtype=float)[:, 1]
    return float(y.max() - y.min())


def plausibility(positions_cm: np.ndarray, headings: np.ndarray, t0: int, t1: int, feet: list[int],
                 fps: float, height_cm: float, window_s: float = 2.0) -> dict:
    """Plausibility of the transition frames t0..t1-1 of a blend against the clips next to it.

    `positions_cm` [F, J, 3] are the global joint positions of the whole output (A = frames
    before t0, B = frames from t1; joint 0 is the root), `headings` [F] the root's heading in
    radians. The clips' own figures come from A's last and B's first `window_s` seconds. Ground is
    A's lowest foot height. The transition's span includes A's last and B's first frame, so a jump
    at a seam counts. Keys (cm and cm/frame unless a ratio or a % of `height_cm`):

    * ``skate_cm``, ``clips_skate_cm``: foot skating in contact (:func:`foot_skating`) of the
      transition, and the larger of the two windows';
    * ``penetration_pct``: deepest foot joint of the transition under the ground;
    * ``speed_ratio``: largest joint speed of the transition over the windows' largest;
    * ``foot_level_pct``: how far the transition's lowest-foot median height
      (:func:`lowest_foot_median`) lies outside the range of the two windows' medians;
    * ``root_speed_ratio``: largest planar root speed of the transition over the windows';
    * ``turning_deg``, ``required_turning_deg``: total turning of the transition, and the heading
      difference between A's last and B's first frame it has to make up (the short way round).
    """
    w = max(2, int(round(window_s * fps)))
    ctx_a = positions_cm[max(0, t0 - w): t0]
    ctx_b = positions_cm[t1: t1 + w]
    span = positions_cm[t0 - 1: t1 + 1]
    inner = positions_cm[t0:t1]
    ground = float(positions_cm[:t0, feet, 1].min()) if feet else 0.0
    clips_skate = max(foot_skating(ctx_a, feet, ground), foot_skating(ctx_b, feet, ground))
    speed = max_joint_speed(span, fps) / max(max_joint_speed(ctx_a, fps), max_joint_speed(ctx_b, fps), 1e-12)
    level_t = lowest_foot_median(inner, feet)
    levels = [lowest_foot_median(ctx_a, feet), lowest_foot_median(ctx_b, feet)]
    outside = max(0.0, min(levels) - level_t, level_t - max(levels)) if feet else 0.0
    root = positions_cm[:, 0]
    root_clips = max(root_planar_speed_max(root[max(0, t0 - w): t0], fps),
                     root_planar_speed_max(root[t1: t1 + w], fps))
    h = np.asarray(headings, dtype=float)
    required = abs(float(np.degrees(np.angle(np.exp(1j * (h[t1] - h[t0 - 1]))))))
    pct = 100.0 / height_cm
    return {
        "skate_cm": foot_skating(span, feet, ground),
        "clips_skate_cm": clips_skate,
        "penetration_pct": penetration_cm(inner, feet, ground) * pct,
        "speed_ratio": speed,
        "foot_level_pct": outside * pct,
        "root_speed_ratio": root_planar_speed_max(root[t0 - 1: t1 + 1], fps) / max(root_clips, 1e-12),
        "turning_deg": total_turning_deg(h[t0 - 1: t1 + 1]),
        "required_turning_deg": required,
    }
