"""The shipped sample clips, generated: a walk and a golf-like swing on a CMU-like skeleton.

``python -m lsopa_cli.samples DIR`` (``make samples``) writes ``walk.asf`` + ``walk.amc`` (CMU
Acclaim format, 120 fps), and ``walk.bvh`` and ``swing.bvh`` converted from them with the project's
own ASF/AMC reader and BVH writer. Everything is a closed-form function of time: the same code
always writes the same bytes.

The skeleton follows the CMU ASF layout (root, hip joints, femur/tibia/foot/toes, three spine
segments, neck, head, clavicle/humerus/radius/wrist), lengths in the CMU unit (`:units length 0.45`,
i.e. 1/0.45 inch), Y up, facing +Z, arms out sideways in the rest pose. Angles below are the AMC dof
values in degrees; for the arms, rz lowers the arm from the T-pose and ry swings it forward/back.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

FPS = 120
SECONDS = 4.0

# (name, parent, direction, length, dofs)
BONES = [
    ("lhipjoint", "root", (0.66, -0.71, 0.25), 2.5, ""),
    ("lfemur", "lhipjoint", (0.34, -0.94, 0.0), 7.6, "rx ry rz"),
    ("ltibia", "lfemur", (0.34, -0.94, 0.0), 7.3, "rx"),
    ("lfoot", "ltibia", (0.0, -0.4, 0.92), 2.3, "rx rz"),
    ("ltoes", "lfoot", (0.0, 0.0, 1.0), 1.2, "rx"),
    ("rhipjoint", "root", (-0.66, -0.71, 0.25), 2.5, ""),
    ("rfemur", "rhipjoint", (-0.34, -0.94, 0.0), 7.6, "rx ry rz"),
    ("rtibia", "rfemur", (-0.34, -0.94, 0.0), 7.3, "rx"),
    ("rfoot", "rtibia", (0.0, -0.4, 0.92), 2.3, "rx rz"),
    ("rtoes", "rfoot", (0.0, 0.0, 1.0), 1.2, "rx"),
    ("lowerback", "root", (0.0, 1.0, -0.05), 2.1, "rx ry rz"),
    ("upperback", "lowerback", (0.0, 1.0, 0.0), 2.1, "rx ry rz"),
    ("thorax", "upperback", (0.0, 1.0, 0.02), 2.1, "rx ry rz"),
    ("lowerneck", "thorax", (0.0, 1.0, 0.1), 1.6, "rx ry rz"),
    ("head", "lowerneck", (0.0, 1.0, 0.1), 2.9, "rx ry rz"),
    ("lclavicle", "thorax", (0.95, 0.3, 0.0), 3.0, "ry rz"),
    ("lhumerus", "lclavicle", (1.0, 0.0, 0.0), 5.0, "rx ry rz"),
    ("lradius", "lhumerus", (1.0, 0.0, 0.0), 3.6, "rx"),
    ("lwrist", "lradius", (1.0, 0.0, 0.0), 1.5, "ry"),
    ("rclavicle", "thorax", (-0.95, 0.3, 0.0), 3.0, "ry rz"),
    ("rhumerus", "rclavicle", (-1.0, 0.0, 0.0), 5.0, "rx ry rz"),
    ("rradius", "rhumerus", (-1.0, 0.0, 0.0), 3.6, "rx"),
    ("rwrist", "rradius", (-1.0, 0.0, 0.0), 1.5, "ry"),
]
ROOT_HEIGHT = 16.6   # hip height of this skeleton standing, in ASF units


def _smooth(t, t0, t1):
    """0 before t0, 1 after t1, a smooth (C1) ramp between."""
    s = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return s * s * (3 - 2 * s)


def walk(t: np.ndarray) -> dict[str, np.ndarray]:
    """AMC dof values [F, n] per bone for a straight walk along +Z (1.1 s gait cycle)."""
    ph = 2 * np.pi * t / 1.1
    zeros = np.zeros_like(t)
    speed = 22.0                      # ASF units per second (~1.25 m/s)
    hip_l = -22 * np.sin(ph) - 5      # thigh swing: negative = forward
    hip_r = 22 * np.sin(ph) - 5
    # The knee bends most while its leg swings forward (just after toe-off).
    knee_l = 8 + 28 * np.clip(np.sin(ph - 0.9), 0, None) ** 1.5 + 6 * np.clip(-np.sin(ph), 0, None)
    knee_r = 8 + 28 * np.clip(np.sin(ph + np.pi - 0.9), 0, None) ** 1.5 + 6 * np.clip(np.sin(ph), 0, None)
    v = {
        "root": np.stack([zeros, ROOT_HEIGHT + 0.6 + 0.3 * np.cos(2 * ph), speed * t,
                          zeros + 2, 4 * np.sin(ph), 2 * np.sin(ph)], axis=1),
        "lfemur": np.stack([hip_l, zeros, zeros - 2], axis=1),
        "rfemur": np.stack([hip_r, zeros, zeros + 2], axis=1),
        "ltibia": knee_l[:, None],
        "rtibia": knee_r[:, None],
        "lfoot": np.stack([-8 * np.sin(ph + 0.6), zeros], axis=1),
        "rfoot": np.stack([8 * np.sin(ph + 0.6), zeros], axis=1),
        "ltoes": (10 * np.clip(np.sin(ph - 0.3), 0, None))[:, None],
        "rtoes": (10 * np.clip(-np.sin(ph - 0.3), 0, None))[:, None],
        "lowerback": np.stack([zeros + 3, -3 * np.sin(ph), zeros], axis=1),
        "upperback": np.stack([zeros + 1, -2 * np.sin(ph), zeros], axis=1),
        "thorax": np.stack([zeros, -2 * np.sin(ph), zeros], axis=1),
        "lowerneck": np.stack([zeros - 3, 3 * np.sin(ph), zeros], axis=1),
        "head": np.stack([zeros + 2, 2 * np.sin(ph), zeros], axis=1),
        "lclavicle": np.stack([zeros, zeros - 5], axis=1),
        "rclavicle": np.stack([zeros, zeros + 5], axis=1),
        # Arms swing opposite to the legs of their side.
        "lhumerus": np.stack([zeros, 20 * np.sin(ph), zeros - 75], axis=1),
        "rhumerus": np.stack([zeros, 20 * np.sin(ph), zeros + 75], axis=1),
        "lradius": (15 + 8 * np.clip(-np.sin(ph), 0, None))[:, None],
        "rradius": (15 + 8 * np.clip(np.sin(ph), 0, None))[:, None],
        "lwrist": zeros[:, None],
        "rwrist": zeros[:, None],
    }
    return v


def swing(t: np.ndarray) -> dict[str, np.ndarray]:
    """AMC dof values for a golf-like swing: address, backswing, fast downswing, follow-through."""
    zeros = np.zeros_like(t)
    back = _smooth(t, 0.9, 1.9)                  # 0 -> 1 over the backswing
    down = _smooth(t, 2.0, 2.35)                 # 0 -> 1 over the fast downswing
    follow = _smooth(t, 2.35, 3.0)
    twist = 95 * back - 95 * down - 70 * follow  # torso turn about the vertical (+ = backswing)
    top = back * (1 - down)                      # 1 at the top of the backswing
    waggle = 3 * np.sin(2 * np.pi * t / 0.6) * (1 - _smooth(t, 0.5, 0.9))
    knee = 22 + 6 * back * (1 - down)
    v = {
        "root": np.stack([zeros, ROOT_HEIGHT + 1.25 + zeros, zeros, zeros + 8, 0.25 * twist, zeros], axis=1),
        "lfemur": np.stack([zeros - 22, -0.1 * twist, zeros - 9], axis=1),
        "rfemur": np.stack([zeros - 22, -0.1 * twist, zeros + 9], axis=1),
        "ltibia": (knee + 8 * down * (1 - follow))[:, None],
        "rtibia": (knee + 10 * follow)[:, None],
        "lfoot": np.stack([zeros + 14, zeros], axis=1),
        "rfoot": np.stack([zeros + 14 - 25 * follow, zeros], axis=1),
        "ltoes": zeros[:, None],
        "rtoes": (30 * follow)[:, None],
        "lowerback": np.stack([zeros + 20 - 10 * follow, 0.3 * twist, zeros], axis=1),
        "upperback": np.stack([zeros + 10 - 5 * follow, 0.3 * twist, zeros], axis=1),
        "thorax": np.stack([zeros + 5, 0.25 * twist + waggle, zeros], axis=1),
        "lowerneck": np.stack([zeros + 5, -0.6 * twist, zeros], axis=1),
        "head": np.stack([zeros + 10, -0.2 * twist, zeros], axis=1),
        "lclavicle": np.stack([zeros, zeros], axis=1),
        "rclavicle": np.stack([zeros, zeros], axis=1),
        # Address: both arms hang from the bent-over torso to meet in front (ry swings the arm
        # forward, rz turns it about the chest's forward axis). The backswing carries them up
        # over the right shoulder, the follow-through over the left.
        "lhumerus": np.stack([zeros, zeros - 53 - waggle, zeros - 125 - 85 * top + 150 * follow], axis=1),
        "rhumerus": np.stack([zeros, zeros + 53 - waggle, zeros + 125 + 70 * top - 150 * follow], axis=1),
        "lradius": (5 + zeros)[:, None],
        "rradius": (10 + 50 * top + 40 * follow)[:, None],
        "lwrist": (20 * top)[:, None],
        "rwrist": (-20 * top)[:, None],
    }
    return v


def asf_text() -> str:
    lines = ["# lsopa sample skeleton (CMU-like), written by lsopa_cli.samples", ":version 1.10",
             ":name lsopa-sample", ":units", "  mass 1.0", "  length 0.45", "  angle deg",
             ":documentation", "  generated sample clip for lsopa", ":root", "   order TX TY TZ RX RY RZ",
             "   axis XYZ", "   position 0 0 0", "   orientation 0 0 0", ":bonedata"]
    for k, (name, _, direction, length, dofs) in enumerate(BONES, 1):
        d = np.asarray(direction) / np.linalg.norm(direction)
        lines += ["  begin", f"     id {k}", f"     name {name}",
                  "     direction " + " ".join(f"{c:.6f}" for c in d),
                  f"     length {length}", "     axis 0 0 0  XYZ"]
        if dofs:
            lines.append(f"    dof {dofs}")
            lines.append("    limits " + "\n           ".join("(-180.0 180.0)" for _ in dofs.split()))
        lines.append("  end")
    lines += [":hierarchy", "  begin"]
    children: dict[str, list[str]] = {}
    for name, parent, *_ in BONES:
        children.setdefault(parent, []).append(name)
    for parent, kids in children.items():
        lines.append(f"    {parent} {' '.join(kids)}")
    lines += ["  end", ""]
    return "\n".join(lines)


def amc_text(values: dict[str, np.ndarray]) -> str:
    n = len(values["root"])
    names = ["root"] + [name for name, *_, dofs in BONES if dofs]
    out = ["# lsopa sample motion, written by lsopa_cli.samples", ":FULLY-SPECIFIED", ":DEGREES"]
    for f in range(n):
        out.append(str(f + 1))
        for name in names:
            out.append(name + " " + " ".join(f"{x:.6f}" for x in values[name][f]))
    out.append("")
    return "\n".join(out)


def generate(out_dir: str | Path) -> list[Path]:
    """Write the sample clips into out_dir; returns the paths written."""
    from .formats.asfamc import load_asfamc
    from .formats.bvh import channels_from_motion, write_bvh

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = np.arange(int(SECONDS * FPS)) / FPS
    written = []
    (out / "walk.asf").write_text(asf_text(), encoding="utf-8")
    written.append(out / "walk.asf")
    for name, motion_fn in (("walk", walk), ("swing", swing)):
        amc = out / f"{name}.amc"
        amc.write_text(amc_text(motion_fn(t)), encoding="utf-8")
        motion = load_asfamc(amc, out / "walk.asf", fps=FPS)
        values = channels_from_motion(motion.skeleton, motion.rotations, motion.root_positions)
        write_bvh(out / f"{name}.bvh", motion.skeleton, values, FPS)
        written.append(out / f"{name}.bvh")
        if name == "walk":
            written.append(amc)
        else:
            amc.unlink()  # only the walk ships as ASF/AMC
    return written


if __name__ == "__main__":
    for path in generate(sys.argv[1] if len(sys.argv) > 1 else "data_samples"):
        print(path)
