"""The model group (lsopa.model; a refit group holds the same keys and more): a fitted GPDM's
learned state and the record of its fit, and the fit that makes one; or, for a method that uses
no model, the record that the fit was skipped (SkippedModel)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from ..artifact_layout import check_group
from ..models.kernels import KERNEL_KEYS
from .common import present

if TYPE_CHECKING:
    from ..models.gpdm import GPDM

# The kernel names a model group records, and the kernels meant when it records none. They are
# written only when they differ from these defaults, so a default fit's group holds exactly what
# it held before the kernels could be chosen.
DEFAULT_KERNELS = {key: default for key, (_, default) in KERNEL_KEYS.items()}
# The fit's record: field -> group key ("lambda" is a Python keyword).
RECORD = {"objective_trace": "objective_trace", "objective": "objective", "stop_reason": "stop_reason",
          "n_iter": "n_iter", "lam": "lambda", "inducing": "inducing"}


@dataclass
class Model:
    X: np.ndarray                          # [N, q] latents
    alpha: np.ndarray                      # [A] dynamics kernel parameters
    beta: np.ndarray                       # [B] observation kernel parameters
    w: np.ndarray                          # [D] output scales
    Y: np.ndarray                          # [N, D] the poses fitted, uncentred
    mean: np.ndarray                       # [D] the pose the map falls back to
    # [S] int64 sequence starts (the fit's: A's and B's; the refit's: [0]). None only for a
    # refit group read without one: the refit layout does not require it.
    starts: np.ndarray | None = None
    # None = the default kernel (DEFAULT_KERNELS), which the group leaves unnamed.
    dynamics_kernel: str | None = None
    observation_kernel: str | None = None
    # The fit's record. The layout does not require it (nothing downstream reads it), so a
    # group read from a file may lack it: None then.
    objective_trace: np.ndarray | None = None
    objective: float | None = None
    stop_reason: str | None = None
    n_iter: int | None = None
    lam: float | None = None
    # The sparse fit's inducing-latent count (models.sparse); None = the exact fit, which the
    # group leaves unnamed (a default fit's group holds what it held before).
    inducing: int | None = None

    skipped: ClassVar[bool] = False

    def kernels(self) -> dict:
        """{"dynamics_kernel": name, "observation_kernel": name}, defaults filled in."""
        return {key: default if getattr(self, key) is None else getattr(self, key)
                for key, default in DEFAULT_KERNELS.items()}

    def gpdm(self) -> GPDM:
        """The fitted estimator, rebuilt from the stored arrays (no refit)."""
        from ..models.gpdm import GPDM    # the estimator (scipy's optimiser): loaded when a stage needs it

        return GPDM.from_fitted(self.X, self.alpha, self.beta, self.w, self.Y, self.mean,
                                **self.kernels())

    def to_group(self) -> dict:
        fields = ("X", "alpha", "beta", "w", "Y", "mean", "starts", *DEFAULT_KERNELS)
        return present({**{key: getattr(self, key) for key in fields},
                        **{key: getattr(self, name) for name, key in RECORD.items()}})

    @classmethod
    def from_group(cls, group: dict, path: str | None = None, name: str = "model") -> Model | SkippedModel:
        """The model of a group (a SkippedModel if the fit was skipped); name = "refit" reads a
        refit group's model under the refit layout (the keys of its own it ignores)."""
        if group.get("skipped", 0):
            return SkippedModel(group.get("reason"))
        check_group(name, group, path)
        return cls(**{key: group[key] for key in ("X", "alpha", "beta", "w", "Y", "mean")},
                   **{key: group.get(key) for key in ("starts", *DEFAULT_KERNELS)},
                   **{field: group.get(key) for field, key in RECORD.items()})


@dataclass
class SkippedModel:
    """No model: the fit was skipped because the method uses none (`reason` says so). A pose
    method's solve and the refit read nothing of it."""
    reason: str | None = None
    skipped: ClassVar[bool] = True
    stop_reason: ClassVar[str] = "skipped"

    def to_group(self) -> dict:
        return present({"skipped": 1, "reason": self.reason})


def gpdm_options(config: dict, n_features: int, q: int) -> dict:
    """GPDM constructor arguments but max_iter from the `fit` config section (lambda 'balanced' = D/q)."""
    cfg = config["fit"]
    lam = n_features / q if cfg["lambda"] == "balanced" else float(cfg["lambda"])
    return {
        "lam": lam,
        "kappa": float(cfg["kappa"]),
        "bounds": {k: tuple(v) for k, v in cfg["bounds"].items()},
        "gtol": float(cfg["gtol"]),
        # Stop on the projected gradient (or the cap) only, not on a small relative decrease.
        "ftol": 0.0,
        "fixed_kernels": cfg["kernels"] == "fixed",
        **{key: cfg[key] for key in DEFAULT_KERNELS},
    }


def run_fit(Y: np.ndarray, X0: np.ndarray, starts: Sequence[int], alpha0: ArrayLike, beta0: ArrayLike,
            w0: ArrayLike, options: dict, max_iter: int,
            progress: Callable[[int, float], None] | None = None) -> Model:
    """Fit and return the model (the GPDM centres Y itself and keeps the mean for the map)."""
    from ..models.gpdm import GPDM

    gp = GPDM(max_iter=max_iter, **options).fit(Y, X0, starts, alpha0, beta0, w0, progress=progress)
    return Model(
        X=gp.X_, alpha=gp.alpha_, beta=gp.beta_, w=gp.w_, Y=np.asarray(Y, dtype=float), mean=gp.mean_,
        starts=np.asarray(starts, dtype=np.int64),
        objective_trace=np.asarray(gp.objective_trace_, dtype=float), objective=float(gp.objective_),
        stop_reason=gp.stop_reason_, n_iter=int(gp.n_iter_), lam=float(options["lam"]),
        inducing=options.get("inducing"),
        **{key: options[key] for key, default in DEFAULT_KERNELS.items() if options[key] != default},
    )
