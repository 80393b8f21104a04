"""No output over an input: every file a command writes is checked, before any work, against
every file it reads, the companions those imply (the ASF ingest finds next to an AMC) and the
command's other outputs.

`check_command` reads a command's options from click's context: the outputs are the parameters
in OUTPUT_PARAMS (``-o``, ``--time-file``), the inputs every other path parameter. Commands that
read more than their arguments name (a library's clips, a batch's pairs) add those with
`check_not_over`.
"""

from __future__ import annotations

import os

from .errors import InputError
from .fileio import display_path

OUTPUT_PARAMS = {"output": "the output (-o)", "time_file": "--time-file"}


def companions(path) -> list[str]:
    """The files a clip at `path` implies (an .amc's .asf where ingest finds it); none for a
    file of no registered clip format."""
    from . import formats

    try:
        companion = formats.format_of(path).companion
    except InputError:
        return []
    return [] if companion is None else [str(companion.find(path))]


def _key(path) -> str:
    return os.path.realpath(path)


def check_not_over(output, files, what: str, label: str = "the output") -> None:
    """InputError if `output` names one of `files` (links followed)."""
    if output is None:
        return
    target = _key(output)
    for f in files:
        if f is not None and _key(f) == target:
            raise InputError(f"{label} would overwrite {what} {display_path(f)}; choose another file name",
                             display_path(output))


def check_command(ctx) -> None:
    """The outputs of the command in click context `ctx` against its inputs and each other."""
    import click

    if ctx is None:
        return
    params = {p.name: p for p in ctx.command.params}
    outputs = {name: ctx.params.get(name) for name in OUTPUT_PARAMS if ctx.params.get(name)}
    inputs = []
    for name, value in ctx.params.items():
        if name in OUTPUT_PARAMS or value is None or name not in params:
            continue
        if isinstance(params[name].type, click.Path) and isinstance(value, (str, bytes, os.PathLike)):
            inputs.append(value)
            inputs += companions(value)
    for name, out in outputs.items():
        check_not_over(out, inputs, "an input", OUTPUT_PARAMS[name])
    names = list(outputs)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            check_not_over(outputs[b], [outputs[a]], OUTPUT_PARAMS[a], OUTPUT_PARAMS[b])
