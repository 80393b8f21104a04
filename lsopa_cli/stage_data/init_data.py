"""The init group (lsopa.init and every later artifact): the standardised pose features of A's
and B's context windows and the PCA latents the fit starts from."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..artifact_layout import check_group
from ..features import FeatureSpec
from .common import present


@dataclass
class InitData:
    Y: np.ndarray                   # [N, D] standardised features, A's window then B's
    raw: np.ndarray                 # [N, R] the features before standardising
    X0: np.ndarray                  # [N, q] PCA latents, the fit's start
    starts: np.ndarray              # [2] int64: where A's and B's windows start in Y
    spec: FeatureSpec               # how raw became Y (and back)
    model_fps: float
    # [q]; nothing downstream reads it, and a group read from a file may lack it.
    pca_explained_variance: np.ndarray | None = None

    @property
    def n_a(self) -> int:
        """Frames of A's window (B's window starts there)."""
        return int(self.starts[1])

    def to_group(self) -> dict:
        return present({"Y": self.Y, "raw": self.raw, "X0": self.X0, "starts": self.starts,
                        "spec": self.spec.as_group(), "model_fps": self.model_fps,
                        "pca_explained_variance": self.pca_explained_variance})

    @classmethod
    def from_group(cls, group: dict, path: str | None = None, name: str = "init") -> InitData:
        check_group(name, group, path)
        return cls(group["Y"], group["raw"], group["X0"], group["starts"], FeatureSpec.from_group(group["spec"]),
                   group["model_fps"], group.get("pca_explained_variance"))
