"""The stages, in one table: what each is called, the artifact it writes, the config sections it
reads, the groups its artifact holds and the function that does it. The config (which sections
a stage's stamp covers), the artifacts (schemas and required groups), the runner
(:mod:`lsopa_cli.pipeline`, the only caller of the functions), the batch rules and the docs all
read this table; nothing else lists the stages.

A stage's function is the function of its name in its module, ``lsopa_cli.stages.<name>``; the
table imports it when a stage first runs (``Stage.function``), so reading the table (the config,
the artifacts, ``lsopa --version`` and ``lsopa config``) loads none of the stages' numerics
(scipy's optimisers and interpolators, h5py, the models).

A stage function takes its inputs' stage data, then the part of the config it reads
(``Stage.config``: its own sections and nothing else), then options that are not config (a
progress callback, a warning sink, the clip's file options).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import NamedTuple


class Stage(NamedTuple):
    name: str                    # the subcommand
    schema: str | None           # the artifact it writes (export writes a BVH)
    sections: tuple[str, ...]    # the config sections it reads
    groups: tuple[str, ...]      # the groups its artifact must hold
    inputs: tuple[str, ...]      # the stage data it takes, by group name (ingest takes a file)
    output: str                  # the group it adds ("frames": export's, which no artifact holds)
    # The config the stage is given and records, when it is not simply its sections: the fit of
    # a method that uses no model reads only the method's name (and makes no model).
    view: Callable[[dict], dict] | None = None

    @property
    def function(self) -> Callable:
        """Its pure step: lsopa_cli.stages.<name>.<name>, imported on first use."""
        return getattr(importlib.import_module(f"{__package__}.stages.{self.name}"), self.name)

    def config(self, config: dict) -> dict:
        """The part of `config` this stage reads: {section: {...}}."""
        if self.view is not None:
            return self.view(config)
        return {section: config[section] for section in self.sections}


def _fit_view(config: dict) -> dict:
    """fit reads its section when the method uses the model; otherwise only solve.method, so
    editing fit with a pose method reruns nothing, and switching to a latent method reruns it."""
    from .stages.fit import model_used

    if model_used(config["solve"]["method"]):
        return {"fit": config["fit"]}
    return {"solve": {"method": config["solve"]["method"]}}


def _solve_view(config: dict) -> dict:
    """solve reads its section, and export's when it searches: a candidate cut is judged by the
    finished transition it makes (transition.cut_choice), so how export finishes it counts."""
    if config["solve"].get("search") is not None:
        return {"solve": config["solve"], "export": config["export"]}
    return {"solve": config["solve"]}


STAGES = (
    Stage("ingest", "lsopa.clip", ("ingest",), ("clip",), (), "clip"),
    Stage("init", "lsopa.init", ("init",), ("clip_a", "clip_b", "init"), ("clip_a", "clip_b"), "init"),
    Stage("fit", "lsopa.model", ("fit",), ("clip_a", "clip_b", "init", "model"), ("init",), "model",
          _fit_view),
    Stage("solve", "lsopa.transition", ("solve", "export"), ("clip_a", "clip_b", "init", "model", "transition"),
          ("clip_a", "clip_b", "init", "model"), "transition", _solve_view),
    Stage("refit", "lsopa.refit", ("fit", "refit"), ("clip_a", "clip_b", "init", "model", "transition", "refit"),
          ("model", "transition"), "refit"),
    Stage("export", None, ("export",), (), ("clip_a", "clip_b", "init", "transition", "refit"), "frames"),
)
BY_NAME = {s.name: s for s in STAGES}
