"""The paper's figures for one case: Er per frame (its Fig. 5), the latent space with each
method's transition path (Figs. 1 and 3), and stick-figure filmstrips (Fig. 4)."""

from __future__ import annotations

import numpy as np

from ..viz import pyplot, filmstrip

COLORS = {"truth": "k", "lsopa": "C3", "linear": "C0", "random": "C2", "slerp": "C1", "hermite": "C4"}
LABELS = {"lsopa": "LSOPA", "linear": "LI", "random": "RI", "slerp": "SLERP", "hermite": "Hermite"}


def error_figure(metrics: dict, path, title: str) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for name, m in metrics["methods"].items():
        er = np.asarray(m["er_cm"])
        ax.plot(np.arange(1, len(er) + 1), er, color=COLORS.get(name), lw=1.6,
                label=f"{LABELS.get(name, name)} (mean {m['mean_er_cm']:.1f})")
    ax.set_xlabel("transition frame (source rate)")
    ax.set_ylabel("Er, mean joint error (cm)")
    ax.set_title(title, fontsize=10)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def latent_figure(model_latents: np.ndarray, n_a: int, paths: dict, path, title: str,
                  variances: dict | None = None) -> None:
    """Latents of A (blue dots) and B (orange), and each method's path from A's last to B's
    first latent, in the (x1, x2) and (x1, x3) planes."""
    plt = pyplot()
    q = model_latents.shape[1]
    planes = [(0, 1), (0, 2)] if q >= 3 else [(0, min(1, q - 1))]
    fig, axes = plt.subplots(1, len(planes), figsize=(5.2 * len(planes), 4.4), squeeze=False)
    a, b = model_latents[:n_a], model_latents[n_a:]
    for ax, (i, j) in zip(axes[0], planes):
        ax.plot(a[:, i], a[:, j], ".-", color="C0", alpha=0.35, ms=4, lw=0.6, label="A (context)")
        ax.plot(b[:, i], b[:, j], ".-", color="C1", alpha=0.35, ms=4, lw=0.6, label="B (context)")
        for name, lat in paths.items():
            full = np.concatenate([a[-1:], lat, b[:1]])
            label = LABELS.get(name, name)
            if variances and name in variances:
                label += f" (max var {np.max(variances[name]):.2f})"
            ax.plot(full[:, i], full[:, j], "o-", color=COLORS.get(name), ms=3, lw=1.4, label=label)
        ax.plot(*a[-1, [i, j]], "k^", ms=8)
        ax.plot(*b[0, [i, j]], "ks", ms=7)
        ax.set_xlabel(f"x{i + 1}")
        ax.set_ylabel(f"x{j + 1}")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title + "   (triangle: A's last latent a, square: B's first latent b)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def filmstrip_figure(rows: list[tuple[str, np.ndarray]], parents, path, title: str, frames: int = 9) -> None:
    filmstrip([(LABELS.get(n, n), p) for n, p in rows], parents, path, frames=frames, title=title,
              colors=[COLORS.get(n, "C7") for n, _ in rows])


def case_figures(result, out_dir) -> None:
    """error.png, latent.png, filmstrip.png for one evaluated case (runner.CaseResult)."""
    name = result.case["name"]
    error_figure(result.metrics, out_dir / "error.png", f"{name}: Er per transition frame")
    paths = {m: r.latents for m, r in result.methods.items() if r.latents is not None}
    if result.model_latents is not None:
        latent_figure(result.model_latents, result.n_a, paths, out_dir / "latent.png", name,
                      {m: r.variance for m, r in result.methods.items() if r.variance is not None})
    truth = result.truth_cm
    rows = [("truth", truth)] + [(m, np.concatenate([truth[:1], r.positions_cm, truth[-1:]]))
                                 for m, r in result.methods.items()]
    filmstrip_figure(rows, result.parents, out_dir / "filmstrip.png",
                     f"{name}: A's last frame, the gap, B's first frame")
