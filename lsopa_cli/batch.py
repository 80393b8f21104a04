"""Make rules for batch blending: every stage artifact of every clip pair is a make target.

`make batch PAIRS=pairs.txt` includes the rules this module writes (`lsopa batch-rules`):

    BUILD/cfg/<stage>.json        the config sections a stage reads; rewritten only when they
                                  change, so an edit reruns only the stages that read it
    BUILD/inputs/<clip>.sha256    the content hash of a clip (and its ASF); rewritten only when
                                  the content changes, so make reruns on content, not on mtimes
    BUILD/clips/<clip>.h5         ingest, once per clip (shared by the pairs that use it)
    BUILD/pairs/<A>--<B>/*.h5     init, fit (model), solve (transition), refit
    OUT/<A>--<B>.bvh              export
    OUT/transitions.csv, .json    the transition table (`lsopa table`), one row per pair

The stages are pattern rules (their size does not grow with the pairs: a 1,000-clip library's
999,000 pairs are one list of outputs). Ingest is one rule per clip; a pair's four artifacts and
its BVH are one pattern rule with five targets (make runs such a rule once for all of them) run
by one `lsopa chain` call: the stages of a pair in one process, not five. It keeps every artifact
whose stage's config and inputs have not changed and reruns the stages from the first that has,
so an edit to one config section still reruns only the stages that read it and those after
them. Every stage also writes its wall time next to its output (``FILE.time``) for the table.

A pairs file has one pair a line, `A B` (paths relative to where make runs); blank lines and
`#` comments are ignored. Every path a rule names must be a *portable path* (SAFE_PATH): make
and a shell see these names, and a name such as `` `id`.bvh `` or ``$(shell ...)`` must never
reach either as code, so anything else is refused with one error, in `lsopa pairs` before it
writes a pairs file, and here before a rule is written.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections import Counter
from pathlib import Path

from .errors import InputError, quote
from .fileio import atomic_write, display_path, read_bounded, sha256_file
from .formats import format_of
from .limits import LIMITS
from .pipeline import PAIR_FILES
from .stage_table import STAGES as STAGE_TABLE

STAGES = tuple(s.name for s in STAGE_TABLE)

# The POSIX portable file-name characters and '/': nothing make expands ($ % : # = ;), nothing a
# shell expands or splits on (` $ ; & | < > * ? ' " \ space), nothing a terminal acts on. A
# path must not start with '-' (a command would read it as an option).
SAFE_PATH = re.compile(r"[A-Za-z0-9._/][A-Za-z0-9._/-]*")
SAFE_WORDS = "letters, digits, '.', '_', '-' and '/'; not '-' first"
PAIR_SEPARATOR = "--"      # never inside a clip key (clip_keys), so a pair's name splits one way


def check_path(path, what: str = "clip path", where: str | None = None, line: int | None = None) -> str:
    """`path` as text if it is a portable path (SAFE_PATH), else one InputError: at `where`:`line`
    (a pairs file) naming the path, or at the path itself; the characters shown escaped."""
    text = path if isinstance(path, str) else os.fsdecode(path)
    if not SAFE_PATH.fullmatch(text):
        shown = display_path(text)
        bad = sorted({c for c in text if not re.fullmatch(r"[A-Za-z0-9._/-]", c)})
        named = f"{what} {quote(text)}" if where is not None else what
        detail = ", ".join(quote(c) for c in bad) if bad else "a leading '-'"
        raise InputError(f"{named} has characters make or a shell would act on ({detail}); rename it "
                         f"(allowed: {SAFE_WORDS})", where if where is not None else shown, line)
    return text


def read_pairs(path) -> list[tuple[str, str]]:
    """The pairs of a pairs file, in order; every path portable (check_path), no pair twice.
    Linear in the file's size; a FIFO, a device or a file over LIMITS.pairs_bytes is refused."""
    path = os.fsdecode(path)
    data = read_bounded(path, LIMITS.pairs_bytes, "pairs file")
    # Bytes that are not UTF-8 stay as escapes and fail check_path with their line.
    text = data.decode("utf-8", errors="surrogateescape")
    pairs, seen = [], set()
    for number, line in enumerate(text.split("\n"), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        fields = line.split()
        if len(fields) != 2:
            raise InputError(f"expected two clip paths 'A B', got {len(fields)} fields", path, number)
        for field in fields:
            check_path(field, "clip path", path, number)
        pair = (fields[0], fields[1])
        if pair in seen:
            raise InputError(f"pair '{fields[0]} {fields[1]}' is listed twice", path, number)
        seen.add(pair)
        pairs.append(pair)
    if not pairs:
        raise InputError("no pairs in the file", path)
    return pairs


def clip_keys(clips) -> dict[str, str]:
    """A file-name-safe name per clip: walk.bvh -> walk_bvh (every character but letters, digits
    and '_' becomes '_'). Two clips whose names map alike also get a short hash of their path
    ('-' and 8 hex digits), so keys are unique, and no key holds PAIR_SEPARATOR or starts or
    ends with '-': a pair's name `<A>--<B>` is unique per pair by construction."""
    names = {c: re.sub(r"[^A-Za-z0-9_]", "_", Path(c).name) for c in clips}
    count = Counter(names.values())
    return {c: (f"{n}-{hashlib.sha256(os.fsencode(c)).hexdigest()[:8]}" if count[n] > 1 else n)
            for c, n in names.items()}


def pair_name(key_a: str, key_b: str) -> str:
    return f"{key_a}{PAIR_SEPARATOR}{key_b}"


def clip_files(clip: str) -> list[str]:
    """The files a clip is read from: itself, and its companion (an .amc's .asf) where ingest finds it."""
    companion = format_of(clip).companion
    return [clip] + ([str(companion.find(clip))] if companion is not None else [])


def input_digest(clip: str) -> str:
    """The content hash of what ingest reads for `clip` (its file and companion), one line."""
    parts = []
    for f in clip_files(clip):
        try:
            parts.append(f"{sha256_file(f)}  {f}")
        except OSError as e:
            raise InputError(f"cannot read it: {e.strerror or e}", display_path(f)) from None
    return "\n".join(parts) + "\n"


def write_input_stamps(clips, keys: dict, build: str) -> None:
    """BUILD/inputs/<key>.sha256 per clip, rewritten only when its content hash changed: the
    ingest rules depend on the stamp, so a clip replaced by another with an older mtime
    (`cp -p`) reruns, and a clip only touched does not."""
    folder = Path(build) / "inputs"
    folder.mkdir(parents=True, exist_ok=True)
    for clip in clips:
        stamp = folder / f"{keys[clip]}.sha256"
        digest = input_digest(clip)
        try:
            if stamp.read_text() == digest:
                continue
        except (OSError, UnicodeDecodeError):
            pass
        with atomic_write(stamp) as fh:
            fh.write(digest)


def make_rules(pairs_path: str, config: str, build: str = "build", out: str = "out/batch",
               lsopa: str = "lsopa", stamps: bool = True) -> str:
    """The make rules of a pairs file (and, with `stamps`, the input stamps they depend on)."""
    pairs = read_pairs(pairs_path)
    for value, what in ((pairs_path, "pairs file path"), (config, "--config path"), (build, "--build folder"), (out, "--out folder")):
        check_path(value, what)
    clips = sorted({c for pair in pairs for c in pair})
    key = clip_keys(clips)
    if stamps:
        write_input_stamps(clips, key, build)
    cfg, q = f"{build}/cfg", f"'{config}'"
    # Each temp name holds the shell's PID ($$$$ in make is $$ in the shell): two make runs in
    # one build folder never write the same temp file.
    lines = [f"# generated by `lsopa batch-rules {pairs_path}`: do not edit", "",
             # No built-in implicit rules: make would try each on every one of the 5 targets a
             # pair has (3.4x the planning time at 20,000 pairs).
             "MAKEFLAGS += --no-builtin-rules", ".SUFFIXES:", ".SECONDARY:", ".SECONDEXPANSION:", ""]
    for stage in STAGES:
        lines += [f"{cfg}/{stage}.json: {config} FORCE", "\t@mkdir -p $(@D)",
                  f"\t@{lsopa} config --stage {stage} --config {q} > $@.$$$$.tmp || "
                  "{ rm -f $@.$$$$.tmp; exit 1; }; "
                  "if cmp -s $@.$$$$.tmp $@; then rm $@.$$$$.tmp; else mv $@.$$$$.tmp $@; fi", ""]
    lines += [f"CLIP_{key[c]} := {c}" for c in clips] + [""]
    first, second = (f"{build}/clips/$$({w} $$(subst {PAIR_SEPARATOR}, ,$$*)).h5" for w in ("firstword", "lastword"))
    d = f"{build}/pairs/%"
    lines += [
        f"{build}/clips/%.h5: {build}/inputs/%.sha256 {cfg}/ingest.json", "\t@mkdir -p $(@D)",
        f"\t{lsopa} ingest '$(CLIP_$*)' -o '$@' --config {q} --time-file '$@.time'", "",
        f"{' '.join(f'{d}/{name}' for _, name in PAIR_FILES)} {out}/%.bvh: {first} {second} "
        + " ".join(f"{cfg}/{stage}.json" for stage in STAGES if stage != "ingest"),
        f"\t@mkdir -p '{build}/pairs/$*' '{out}'",
        f"\t{lsopa} chain '$(word 1,$^)' '$(word 2,$^)' --dir '{build}/pairs/$*' -o '{out}/$*.bvh' "
        f"--config {q} --time-files", "",
    ]
    table = f"{out}/transitions.csv"
    lines += ["BATCH_BVHS := \\"] + [f" {out}/{pair_name(key[a], key[b])}.bvh \\" for a, b in pairs] + [""]
    lines += [f"{table}: $(BATCH_BVHS)",
              f"\t{lsopa} table '{pairs_path}' --build '{build}' --out '{out}' -o '$@'", "",
              f"batch: {table}", "", ".PHONY: batch FORCE", "FORCE:", ""]
    return "\n".join(lines)
