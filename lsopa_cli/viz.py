"""Stick-figure pictures of motions (matplotlib, the optional `plot` extra; Agg backend, no display).

Used to look at what the tool makes: sample clips, transitions, evaluation filmstrips.
"""

from __future__ import annotations

import numpy as np


def pyplot():
    try:
        import matplotlib
    except ImportError:  # pragma: no cover - depends on the environment
        from .errors import InputError
        raise InputError("plotting needs matplotlib: pip install 'lsopa[plot]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def project(positions: np.ndarray, view_deg: float) -> np.ndarray:
    """Orthographic view [..., 2] of Y-up positions [..., 3], camera turned view_deg about Y."""
    a = np.radians(view_deg)
    horizontal = positions[..., 0] * np.cos(a) - positions[..., 2] * np.sin(a)
    return np.stack([horizontal, positions[..., 1]], axis=-1)


def filmstrip(rows: list[tuple[str, np.ndarray]], parents, path, frames: int = 8,
              view_deg: float = 60.0, title: str | None = None, colors: list | None = None) -> None:
    """One row of `frames` stick figures per (label, positions [F, J, 3]) entry, frames spread
    evenly over each clip; every panel has the same scale, centred on its own root."""
    plt = pyplot()
    fig, axes = plt.subplots(len(rows), frames, figsize=(1.5 * frames, 2.0 * len(rows) + 0.4), squeeze=False)
    all_pos = np.concatenate([project(p - p[:, :1] * [1, 0, 1], view_deg) for _, p in rows], axis=0)
    half_w = np.abs(all_pos[..., 0]).max() * 1.05
    lo, hi = all_pos[..., 1].min(), all_pos[..., 1].max()
    for r, (label, pos) in enumerate(rows):
        idx = np.linspace(0, len(pos) - 1, frames).round().astype(int)
        for c, f in enumerate(idx):
            ax = axes[r, c]
            p2 = project(pos[f] - pos[f, 0] * [1, 0, 1], view_deg)
            for j, parent in enumerate(parents):
                if parent >= 0:
                    ax.plot(p2[[parent, j], 0], p2[[parent, j], 1], "-", color=colors[r] if colors else f"C{r}", lw=1.6)
            ax.plot(p2[:, 0], p2[:, 1], ".", color="k", ms=2)
            ax.set_xlim(-half_w, half_w)
            ax.set_ylim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{f}", fontsize=7)
            if c == 0:
                ax.set_ylabel(label, fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
