"""Every constant of the finishing step, in one validated object.

The values were chosen on the real CMU takes of ``configs/suites/pairs.yaml`` (and the contact
thresholds, :class:`lsopa_cli.body.ContactParams`, on 02_01, 05_01 and 13_29); the validation
suite ``configs/suites/pairs-validation.yaml`` only reports them. Each says why it has its value.
They describe people, not cases: how long a step takes, how high a foot lifts, how fast a held
foot may be let go.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..body import CONTACT, ContactParams


@dataclass(frozen=True)
class FinishingParams:
    contact: ContactParams = field(default_factory=lambda: CONTACT)

    # --- context and joint range
    context_s: float = 1.0          # A's last and B's first second: what the contacts and ranges see
    limits_margin_deg: float = 15.0  # a joint may bend this far past the clips' range (decoded poses
    #                                  round a little; the box is tight on a still clip)

    # --- root
    root_ramp_s: float = 0.25       # a root-height correction fades in/out over this at the seams
    root_smooth_s: float = 0.2      # ... and is smoothed over this (the lowest foot switches legs)

    # --- plan
    plant_edge_s: float = 0.05      # a contact this near A's last (B's first) frame is a plant on it:
    #                                 the detector sees an edge frame's speed from one side only
    step_min_cm: float = 5.0        # plants further apart than this are joined by a step, closer ones
    #                                 by a slide (a shuffle this small is not seen as skating)
    max_step_legs: float = 0.5      # a step covers at most half a leg length (a slow walk's step);
    #                                 longer distances take several, the feet alternating
    swing_min_s: float = 0.3        # a step's swing lasts at least this (0.3-0.45 s in the CMU walks)
    step_speed_cm_s: float = 150.0  # ... or as long as a foot swinging at this mean speed needs, or at
    #                                 the clips' own pace when they step faster (a walk: 250-330)
    stand_min_s: float = 0.15       # a foot stepping twice while the other stands sets down this long
    #                                 between its steps (half a swing: seen to land and push off;
    #                                 a whole swing's stand, 0.3 s, left no room for two short
    #                                 steps where a person shuffles, and one long stride was taken)
    lift_ratio: float = 0.3         # a step lifts the foot 0.3 x its length ...
    lift_cm: tuple[float, float] = (6.0, 12.0)   # ... within these bounds (a walk's swing: 6-13 cm)
    lift_lead: float = 0.05         # a step's foot rises over this share of its swing before it is
    #                                 carried on, and comes down over as much once over its spot
    #                                 (heel-off, heel-strike): lifted and carried at once, it slides
    #                                 over the floor as it leaves and lands. Chosen on pairs.yaml
    #                                 among 0, 0.05, 0.1, 0.15: most cases within every limit (55/56;
    #                                 skating 0.084 -> 0.076 cm/frame); a longer lead skates less but
    #                                 carries the foot faster (walk -> dance at 1 s past the novelty
    #                                 limit from 0.1)

    # --- targets
    blend_min_s: float = 0.08       # shortest fade of a correction into or out of a plant
    blend_speed_cm_s: float = 100.0  # a fade adds at most this to the foot's own speed
    settle_s: float = 0.25          # a foot held longer than a step comes down flat over this (heel
    #                                 strike to flat foot takes about 0.1 s in a walk; setting a
    #                                 raised heel down to stand, about twice that): no one stands
    #                                 for seconds on a heel or a toe the seam happened to catch
    skim_cm: float = 4.0            # a free foot moving over the floor is lifted to at least this ...
    skim_speed_cm_s: float = 40.0   # ... when it moves faster than a planted foot may (ContactParams'
    #                                 speed_off: faster than this is not a contact)
    skim_rise_s: float = 0.15       # ... rising and coming down smoothly over this
    legs_apart: float = 0.5         # the ankles keep at least this fraction of the clips' closest
    #                                 horizontal approach, and the shins of their closest
    #                                 (legs never pass through each other)
    knee_turn_deg: float = 30.0     # ... and where a foot cannot move (next to a plant), the knees turn
    #                                 out about their hip-ankle lines by at most this (a hip turns a
    #                                 bent leg out 35-45 degrees)
    legs_close: float = 0.05        # ... done when no frame falls short of that gap by more than this
    #                                 share of it (a few millimetres)
    legs_rounds: int = 4            # rounds of moving a free foot away from a standing shin (each
    #                                 solves the legs again; the gap closes within 2-3)

    # --- IK
    knee_speed_deg_s: float = 600.0  # a correction may bend a knee this fast however still the clips'
    #                                  knees are: above a walk's swing (up to 420 deg/s in 02_01),
    #                                  below a snap (the 1 cm a floor catches a straight leg by asks
    #                                  16 degrees at once, 1,900 deg/s at 120 fps)
    soft_reach: float = 0.02        # the last 2% of a leg's reach is approached softly (no knee snap)

    def __post_init__(self):
        positive = ("context_s", "root_ramp_s", "root_smooth_s", "step_min_cm", "max_step_legs",
                    "swing_min_s", "stand_min_s", "step_speed_cm_s", "blend_min_s", "settle_s",
                    "blend_speed_cm_s", "skim_rise_s", "knee_speed_deg_s", "knee_turn_deg")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"finishing parameter {name} must be > 0")
        if not 0 <= self.legs_apart < 1 or not 0 <= self.soft_reach < 0.5 or not 0 < self.legs_close < 1:
            raise ValueError("finishing: legs_apart must lie in [0, 1), soft_reach in [0, 0.5), legs_close in (0, 1)")
        if not 0 <= self.lift_lead < 0.5:
            raise ValueError("finishing: lift_lead must lie in [0, 0.5)")
        if not 0 < self.lift_cm[0] <= self.lift_cm[1]:
            raise ValueError("finishing: lift_cm must be (low, high) with 0 < low <= high")

    def lift(self, length_cm: float) -> float:
        """How high a step of this length lifts the foot (cm)."""
        return float(min(max(self.lift_ratio * length_cm, self.lift_cm[0]), self.lift_cm[1]))

    def swing_frames(self, length_cm: float, fps: float, speed_cm_s: float | None = None) -> int:
        """Frames a step of this length swings, at step_speed_cm_s or the given mean speed."""
        speed = self.step_speed_cm_s if speed_cm_s is None else speed_cm_s
        return max(2, int(round(max(self.swing_min_s, length_cm / speed) * fps)))


DEFAULT = FinishingParams()
