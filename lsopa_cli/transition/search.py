"""--search: where to leave A and where to enter B.

Instead of A's last and B's first frame, the exit is chosen among A's last `seconds` and the
entry among B's first `seconds` (B at A's frame rate) as the pair of lowest matching cost
(transition.matching: pose after the 2-D alignment, joint velocities, foot contacts), plus a
small price on every second of the clips left out (``SearchParams.drop_cm_per_s``), so that a
pair only a little better than the clips' own ends does not throw their motion away. A's frames
after the exit and B's before the entry are dropped from the blend; the rest of both is
untouched (B a rigid copy, placed as always by the root rule).

The matching cost only proposes: :func:`find_cuts` gives the best-matching few cuts, and solve
keeps the first whose finished transition is no less plausible than the clips' own ends make
(transition.cut_choice).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..body import CONTACT, motion_feet
from ..motion_ops import sample
from ..skeleton import Motion, global_transforms
from ..stage_data.clip import slice_motion
from .matching import MATCH, MatchParams, match_cost


@dataclass(frozen=True)
class SearchParams:
    # What one second of A or B left out of the blend costs, in the matching cost's cm: a pair
    # must match 2 cm better (a tenth of a typical exit/entry cost between unrelated takes,
    # 15-40 cm) to drop a second of the user's clips; repeating motion, whose cycles match each
    # other within a few cm, is then cut at the cycle nearest the clips' ends.
    drop_cm_per_s: float = 2.0
    # Frames each clip keeps at least (the pose methods measure end velocities over 2 frames).
    min_frames: int = 3
    # How many cuts (better-matching than the clips' ends) solve judges by the transition each
    # makes, best first: each costs one transition and its finishing (about 0.2 s for 1 s at
    # 120 fps).
    candidates: int = 4
    # Two candidates differ by at least this much at the exit or at the entry (s): cuts a frame
    # or two apart make nearly the same transition, so judging both would waste one.
    distinct_s: float = 0.2
    match: MatchParams = MATCH


SEARCH = SearchParams()


@dataclass(frozen=True)
class Cut:
    exit_frame: int        # A's last frame kept (0-based, of A)
    entry_frame: int       # B's first frame kept (0-based, of B at A's frame rate)
    cost: float            # the matching cost there (cm), the drop price not included
    end_cost: float        # the matching cost of A's last and B's first frame, for comparison


def at_rate(b: Motion, fps: float) -> Motion:
    """B resampled to `fps` (its own skeleton and units), as a blend plays it."""
    if abs(b.fps - fps) < 1e-9:
        return b
    times = np.arange(0.0, (b.n_frames - 1) / b.fps + 1e-9, 1.0 / fps)
    rot, pos = sample(b.rotations, b.root_positions, b.fps, times)
    return Motion(b.skeleton, rot, pos, fps)


# For matching, one threshold pair each (the contact detector's looser, "stays in contact" one),
# not its hysteresis: a clip's first frames have no contact state to carry, and a foot planted
# across a cut would read as planted on one side and lifting on the other.
LOOSE_CONTACT = replace(CONTACT, height_on_cm=CONTACT.height_off_cm, speed_on_cm_s=CONTACT.speed_off_cm_s)


def _positions_cm(motion: Motion, frames: slice):
    """Global joint positions [F, J, 3] (cm, heights above the clip's ground: the level its feet
    stand at, as the blend places B) and foot contacts [F, L] of the frames."""
    sk = motion.skeleton
    feet = motion_feet(sk, motion.rotations, motion.root_positions, motion.fps, LOOSE_CONTACT)
    p = global_transforms(sk, motion.rotations[frames], motion.root_positions[frames])[1] * sk.unit_cm
    p[..., 1] -= feet.ground.level_cm
    return p, feet.contacts[frames].any(axis=-1)


def find_cuts(a: Motion, b: Motion, seconds: float, gap_s: float, params: SearchParams = SEARCH) -> list[Cut]:
    """The exit frames of A and entry frames of B (B at A's frame rate, see at_rate) that match
    best for a transition of gap_s seconds from the exit to the entry (matching.match_cost, plus
    the price of the frames dropped), best first: up to ``params.candidates`` cuts, each
    ``distinct_s`` from the ones before at its exit or its entry, all better than the clips'
    ends, which close the list."""
    fps = a.fps
    n = int(round(seconds * fps)) + 1
    first_a = max(params.min_frames - 1, a.n_frames - n)
    last_b = min(b.n_frames - params.min_frames, n - 1)
    pa, ca = _positions_cm(a, slice(first_a, a.n_frames))
    pb, cb = _positions_cm(b, slice(0, last_b + 1))
    cost = match_cost(pa, pb, fps, ca, cb, params.match, gap_s=gap_s)
    dropped = (np.arange(len(pa))[::-1][:, None] + np.arange(len(pb))[None]) / fps
    priced = cost + params.drop_cm_per_s * dropped
    ends = Cut(a.n_frames - 1, 0, float(cost[-1, 0]), float(cost[-1, 0]))
    near = max(1, int(round(params.distinct_s * fps)))
    rows, cols = np.arange(priced.shape[0])[:, None], np.arange(priced.shape[1])[None]
    end_price, cuts = priced[-1, 0], []
    while len(cuts) < params.candidates:
        i, j = np.unravel_index(int(np.argmin(priced)), priced.shape)
        if not priced[i, j] < end_price:
            break
        cuts.append(Cut(first_a + int(i), int(j), float(cost[i, j]), ends.cost))
        priced = np.where((np.abs(rows - i) < near) & (np.abs(cols - j) < near), np.inf, priced)
    return cuts + [ends]


def cut_clips(a: Motion, b: Motion, cut: Cut | None):
    """A up to its exit frame, B (at A's rate) from its entry frame."""
    b = at_rate(b, a.fps)
    if cut is None:
        return a, b
    return slice_motion(a, 0, cut.exit_frame + 1), slice_motion(b, cut.entry_frame, b.n_frames)
