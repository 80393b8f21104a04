"""The clip group (lsopa.clip, and clip_a / clip_b of every later artifact): a motion and what
ingest recorded about the file it came from."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from ..artifact_layout import CLIP, check_group
from ..skeleton import Motion, Skeleton

# The keys that hold the motion itself; every other key of a clip group is provenance.
MOTION_KEYS = frozenset(key.rstrip("?") for key in CLIP)


def slice_motion(motion: Motion, start: int, end: int) -> Motion:
    values = None if motion.channel_values is None else motion.channel_values[start:end]
    return Motion(motion.skeleton, motion.rotations[start:end], motion.root_positions[start:end],
                  motion.fps, values)


@dataclass
class Clip:
    motion: Motion
    # Plain strings and ints ingest recorded: source_path, source_sha256, source_format,
    # first_frame, setup_frames_dropped and a companion file's <suffix>_path / <suffix>_sha256.
    # Empty for a clip cut in memory (the gap-filling test).
    provenance: dict[str, str | int] = field(default_factory=dict)
    # The artifact the clip was read from, for messages about it; not part of the group.
    origin: str | None = field(default=None, compare=False, repr=False)

    @property
    def where(self) -> str | None:
        """The file a message about this clip names: its source, else the artifact it came in."""
        return self.provenance.get("source_path", self.origin)

    def to_group(self) -> dict:
        motion, sk = self.motion, self.motion.skeleton
        ends = sorted(sk.end_sites)
        group = {
            "joint_names": json.dumps(sk.names),
            "channels": json.dumps([list(c) for c in sk.channels]),
            "parents": np.asarray(sk.parents, dtype=np.int64),
            "offsets": np.asarray(sk.offsets, dtype=float),
            "end_site_joints": np.asarray(ends, dtype=np.int64),
            "end_site_offsets": np.asarray([sk.end_sites[j] for j in ends], dtype=float).reshape(-1, 3),
            "unit_cm": float(sk.unit_cm),
            "fps": float(motion.fps),
            "rotations": np.ascontiguousarray(motion.rotations, dtype=float),
            "root_positions": np.asarray(motion.root_positions, dtype=float),
        }
        if motion.channel_values is not None:
            group["channel_values"] = np.asarray(motion.channel_values, dtype=float)
        group.update(self.provenance)
        return group

    @classmethod
    def from_group(cls, group: dict, path: str | None = None, name: str = "clip") -> Clip:
        """The clip of a group (`name` is the group's name in its artifact, for messages)."""
        check_group(name, group, path)
        ends = group["end_site_joints"]
        skeleton = Skeleton(
            names=json.loads(group["joint_names"]),
            parents=np.asarray(group["parents"]),
            offsets=np.asarray(group["offsets"]),
            channels=[tuple(c) for c in json.loads(group["channels"])],
            end_sites={int(j): group["end_site_offsets"][k] for k, j in enumerate(ends)},
            unit_cm=float(group["unit_cm"]),
        )
        motion = Motion(skeleton, group["rotations"], group["root_positions"], float(group["fps"]),
                        group.get("channel_values"))
        return cls(motion, {k: v for k, v in group.items() if k not in MOTION_KEYS}, path)
