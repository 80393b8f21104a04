"""Error figures of a transition against the frames that were cut out (all lengths in cm).

Er (the paper's eq. 23): per frame, the mean over the M joints of the 3-D distance between the
true and the estimated joint position.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from . import animator
from ..body import Ground, contact_ground, planted_clearance
from ..skeleton import foot_joints  # noqa: F401  (the preview's contact marks; no metric uses it)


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


def foot_skating(points: np.ndarray, ground: float, contact_cm: float = 3.0,
                 clearance: np.ndarray | float = 0.0) -> float:
    """Mean horizontal slide (cm per frame) of foot points [F, ..., 3] while in ground contact.

    A point is in contact over a frame step when it is within `contact_cm` of its own planted
    height (``ground + clearance``; `clearance` broadcasts against the point axes, e.g. [n_legs, 2]
    from :func:`lsopa_cli.body.planted_clearance`: an ankle stands several cm up, a toe at 0) at
    both ends of the step. The contact test is on height alone, not speed: a foot that slides fast
    on the ground is exactly what this measures. 0 when no point touches the ground.
    """
    p = np.asarray(points, dtype=float)
    if p.size == 0 or len(p) < 2:
        return 0.0
    low = p[..., 1] < ground + np.asarray(clearance, dtype=float) + contact_cm
    contact = low[1:] & low[:-1]
    slide = np.linalg.norm(np.diff(p[..., [0, 2]], axis=0), axis=-1)
    return float(slide[contact].mean()) if contact.any() else 0.0


# --- Plausibility figures (global joint positions in cm, [F, J, 3], +Y up) -------------------------
# These need no ground truth, so they also apply to long transitions where nothing was cut out.


def penetration_cm(points: np.ndarray, floor: float) -> float:
    """How far (cm, >= 0) the deepest foot point [F, ..., 3] of any frame goes below the height
    `floor`; 0 when no point is ever below it (or there are no points)."""
    p = np.asarray(points, dtype=float)
    if p.size == 0:
        return 0.0
    return float(max(0.0, floor - p[..., 1].min()))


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
    """[F, len(feet)] bool: each joint of `feet` strictly below ``ground + height_cm`` in each
    frame. Kept for the preview's contact marks (drawing, not measuring)."""
    return positions[:, feet, 1] < ground + height_cm


def lowest_foot_median(points: np.ndarray) -> float:
    """Median over frames of the lowest foot point's height (cm) of points [F, ..., 3]: the level
    the feet actually stand on, robust to a few frames that sink or jump. NaN without points."""
    p = np.asarray(points, dtype=float)
    if p.size == 0:
        return float("nan")
    return float(np.median(p[..., 1].reshape(len(p), -1).min(axis=1)))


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


def facing(headings: np.ndarray, fps: float, seconds: float) -> np.ndarray:
    """[F] where a body faces: its unwrapped heading [F] (radians) averaged over a centred
    window of `seconds` (the ends padded with their own values). The sway of the hips within
    each stride averages out; a turn stays a turn of the same size."""
    h = np.unwrap(np.asarray(headings, dtype=float))
    k = max(1, int(round(seconds * fps)))
    if k == 1 or len(h) < 2:
        return h
    padded = np.pad(h, (k // 2, k - 1 - k // 2), mode="edge")
    return np.convolve(padded, np.ones(k) / k, mode="valid")


def figure_height_cm(rest_positions_cm: np.ndarray) -> float:
    """Height (cm) of a figure from its rest-pose joint positions [J, 3]: top joint minus bottom."""
    y = np.asarray(rest_positions_cm, dtype=float)[:, 1]
    return float(y.max() - y.min())


def _floor(feet_cm, t0: int, t1: int, ground_a, ground_b) -> float:
    """The floor a transition is judged against: the lower of the clips' floors, or of the
    lowest foot point on A's last and B's first frame when a seam frame is lower still."""
    floor = min(ground_a.floor_cm, ground_b.floor_cm)
    seams = [k for k in (t0 - 1, t1) if 0 <= k < len(feet_cm)]
    if feet_cm.size and seams:
        floor = min(floor, float(feet_cm[seams][..., 1].min()))
    return floor


def plausibility(positions_cm: np.ndarray, headings: np.ndarray, t0: int, t1: int, feet_cm: np.ndarray,
                 fps: float, height_cm: float, window_s: float = 2.0, shins=(),
                 contact_cm: float = 3.0, params: animator.MeasureParams | None = None) -> dict:
    """Plausibility of the transition frames t0..t1-1 of a blend against the clips next to it.

    `positions_cm` [F, J, 3] are the global joint positions of the whole output (A = frames
    before t0, B = frames from t1; joint 0 is the root), `headings` [F] the root's heading in
    radians, `feet_cm` [F, n_legs, 2, 3] the foot points (ankle, toe point) of
    :func:`lsopa_cli.body.motion_foot_points_cm` (found from the hierarchy, whatever the joints
    are called), `shins` the legs' (knee, ankle) joint indices. The clips' own figures come from
    A's last and B's first `window_s` seconds (the windows).

    The ground is the one model of :mod:`lsopa_cli.body`: each clip's :class:`~lsopa_cli.body.Ground`
    from its own contact frames (A's from the frames before t0, B's from t1 on). The world's
    ground is A's (B is placed to meet it): the transition's foot points are judged against A's
    level and A's points' planted heights, B's window against B's own. The transition's span
    includes A's last and B's first frame, so a jump at a seam counts. Keys (cm and cm/frame
    unless a ratio, seconds or a % of `height_cm`):

    * ``skate_cm``, ``clips_skate_cm``: foot skating in contact (:func:`foot_skating`: a point
      within `contact_cm` of its planted height) of the transition, and the larger of the windows';
    * ``penetration_pct``: deepest foot point of the transition under the floor, the lower of the
      two clips' floors (how deep each clip's own contacts go, ``Ground.floor_cm``): the
      transition may go as deep as either clip's feet do when they stand, or as A's last and
      B's first frame's feet are (it has to meet them), no deeper;
    * ``speed_ratio``: largest joint speed of the transition over the windows' largest;
    * ``foot_level_pct``: how far the transition's lowest-foot median height
      (:func:`lowest_foot_median`) lies outside the range of the two windows' medians;
    * ``root_speed_ratio``: largest planar root speed of the transition over the windows';
    * ``turning_deg``, ``required_turning_deg``: total turning of where the transition faces
      (:func:`facing`: the heading averaged over ``facing_s``, so the hips' sway within each
      stride is not counted as turning), and the difference of that facing between A's last
      and B's first frame, which it has to make up (the short way round);
    * the animator's measures (:mod:`lsopa_cli.evaluation.animator`): ``novelty_ratio``,
      ``legs_ratio``, ``root_dip_pct``, ``seam_acc_ratio``, ``still_s`` and ``clips_still_s``.
    """
    params = animator.MEASURES if params is None else params
    if window_s != params.window_s:
        params = replace(params, window_s=float(window_s))
    wa, wb = animator.windows(len(positions_cm), t0, t1, fps, params.window_s)
    feet_cm = np.asarray(feet_cm, dtype=float)
    has_feet = feet_cm.size > 0
    ground_a = contact_ground(feet_cm[:t0], fps) if has_feet else Ground(0.0, 0.0)
    ground_b = contact_ground(feet_cm[t1:], fps) if has_feet else Ground(0.0, 0.0)
    clear_a = planted_clearance(feet_cm[:t0], ground_a.level_cm) if has_feet else 0.0
    clear_b = planted_clearance(feet_cm[t1:], ground_b.level_cm) if has_feet else 0.0
    span = positions_cm[t0 - 1: t1 + 1]
    feet_span = feet_cm[t0 - 1: t1 + 1]
    clips_skate = max(foot_skating(feet_cm[wa], ground_a.level_cm, contact_cm, clear_a),
                      foot_skating(feet_cm[wb], ground_b.level_cm, contact_cm, clear_b))
    speed = max_joint_speed(span, fps) / max(max_joint_speed(positions_cm[wa], fps),
                                             max_joint_speed(positions_cm[wb], fps), 1e-12)
    level_t = lowest_foot_median(feet_cm[t0:t1])
    levels = [lowest_foot_median(feet_cm[wa]), lowest_foot_median(feet_cm[wb])]
    outside = max(0.0, min(levels) - level_t, level_t - max(levels)) if has_feet else 0.0
    root = positions_cm[:, 0]
    root_clips = max(root_planar_speed_max(root[wa], fps), root_planar_speed_max(root[wb], fps))
    h = np.asarray(headings, dtype=float)
    face = facing(h, fps, params.facing_s)
    required = abs(float(np.degrees(np.angle(np.exp(1j * (face[t1] - face[t0 - 1]))))))
    pct = 100.0 / height_cm
    still, clips_still = animator.still_s(positions_cm, t0, t1, fps, height_cm, params)
    return {
        "skate_cm": foot_skating(feet_span, ground_a.level_cm, contact_cm, clear_a),
        "clips_skate_cm": clips_skate,
        "penetration_pct": penetration_cm(feet_cm[t0:t1], _floor(feet_cm, t0, t1, ground_a, ground_b)) * pct,
        "speed_ratio": speed,
        "foot_level_pct": outside * pct,
        "root_speed_ratio": root_planar_speed_max(root[t0 - 1: t1 + 1], fps) / max(root_clips, 1e-12),
        "turning_deg": total_turning_deg(face[t0 - 1: t1 + 1]),
        "required_turning_deg": required,
        "novelty_ratio": animator.novelty_ratio(positions_cm, h, t0, t1, fps, params),
        "legs_ratio": animator.legs_ratio(positions_cm, t0, t1, list(shins), fps, params),
        "root_dip_pct": animator.root_dip_pct(positions_cm, t0, t1, ground_a.level_cm, ground_b.level_cm,
                                              fps, height_cm, params),
        "seam_acc_ratio": animator.seam_acc_ratio(positions_cm, t0, t1, fps, params),
        "still_s": still,
        "clips_still_s": clips_still,
    }
