"""The stderr lines solve prints about what --search and --frames auto chose."""

from __future__ import annotations

from .length import LENGTH


def report_lines(trans, config: dict) -> list[str]:
    lines = []
    if getattr(trans, "exit_frame", None) is not None:
        head = f"solve: search ({float(config['solve']['search']):g} s): "
        if int(trans.entry_frame) == 0 and float(trans.match_cost) == float(trans.end_cost):
            lines.append(head + f"kept A's last frame ({int(trans.exit_frame)}) and B's first, matching cost "
                         f"{float(trans.match_cost):.1f} cm")
        else:
            lines.append(head + f"A's exit at frame {int(trans.exit_frame)}, B's entry at frame {int(trans.entry_frame)} "
                         f"(at A's frame rate), matching cost {float(trans.match_cost):.1f} cm (A's last against "
                         f"B's first: {float(trans.end_cost):.1f} cm)")
        declined = int(getattr(trans, "declined", None) or 0)
        if declined:
            lines.append(head + f"{declined} better-matching cut(s) declined: their transitions were less "
                         "plausible than this one (an animator's measure worse, or a limit failed)")
    if getattr(trans, "length_s", None) is not None:
        pose, speed, turn = (float(x) for x in trans.length_parts)
        lines.append(f"solve: frames auto: {float(trans.length_s):.2f} s (pose {pose:.2f} s, speed {speed:.2f} s, "
                     f"turn {turn:.2f} s; within {LENGTH.min_s:g}-{LENGTH.max_s:g} s), {len(trans.rotations)} frames")
    elif config["solve"]["frames"] == "auto" and hasattr(trans, "latents"):
        lines.append(f"solve: frames auto: N' = {len(trans.latents)}")
    return lines
