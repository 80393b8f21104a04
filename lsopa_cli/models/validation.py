"""What the estimators here (PCA, GPDM) share: the not-fitted check, sklearn-style."""

from __future__ import annotations


class NotFittedError(RuntimeError):
    """A model's learned state was asked for before fit."""


def check_is_fitted(model: object, attribute: str = "components_") -> None:
    """NotFittedError unless `model` has been fitted (has its learned `attribute`)."""
    if not hasattr(model, attribute):
        raise NotFittedError(f"this {type(model).__name__} is not fitted yet: call fit first")
