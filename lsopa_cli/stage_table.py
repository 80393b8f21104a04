"""The stages, in one table: what each is called, the artifact it writes, the config sections it
reads, the groups its artifact holds and the function that does it. The config (which sections
a stage's stamp covers), the artifacts (schemas and required groups), the batch rules and the
docs all read this table; nothing else lists the stages.
"""

from __future__ import annotations

from importlib import import_module
from typing import NamedTuple


class Stage(NamedTuple):
    name: str                    # the subcommand
    schema: str | None           # the artifact it writes (export writes a BVH)
    sections: tuple[str, ...]    # the config sections it reads
    groups: tuple[str, ...]      # the groups its artifact must hold
    function: str                # module:function of its pure step

    def run(self, *args, **kwargs):
        module, name = self.function.split(":")
        return getattr(import_module(module, __package__), name)(*args, **kwargs)


STAGES = (
    Stage("ingest", "lsopa.clip", ("ingest",), ("clip",), ".stages.ingest:ingest"),
    Stage("init", "lsopa.init", ("init",), ("clip_a", "clip_b", "init"), ".stages.init:init"),
    Stage("fit", "lsopa.model", ("fit",), ("clip_a", "clip_b", "init", "model"), ".stages.fit:fit"),
    Stage("solve", "lsopa.transition", ("solve",), ("clip_a", "clip_b", "init", "model", "transition"),
          ".stages.solve:solve"),
    Stage("refit", "lsopa.refit", ("fit", "refit"), ("clip_a", "clip_b", "init", "model", "transition", "refit"),
          ".stages.refit:refit"),
    Stage("export", None, ("export",), (), ".stages.export:export"),
)
BY_NAME = {s.name: s for s in STAGES}
