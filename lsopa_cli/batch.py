"""Rules for batch blending: the pairs of a pairs file split into parts, each part one target.

`make batch PAIRS=pairs.txt` includes the rules this module writes (`lsopa batch-rules`); the
Snakemake workflow (workflow/Snakefile) plans the same files through the same functions:

    BUILD/cfg/<stage>.json        the config sections a stage reads; rewritten only when they
                                  change, so an edit reruns only the stages that read it
    BUILD/inputs/<clip>.sha256    the content hash of a clip (and its ASF); rewritten only when
                                  the content changes, so make reruns on content, not on mtimes
    BUILD/clips/<clip>.h5         ingest, once per clip (shared by the pairs that use it)
    BUILD/parts/<n>.pairs         part n's pairs and the content hash of their clips (write_parts)
    BUILD/parts/<n>.done          part n done: every pair of it blended (`lsopa part`)
    BUILD/pairs/<A>--<B>/*.h5     init, fit (model), solve (transition), refit, and chain.json
    OUT/<A>--<B>.bvh              export
    OUT/transitions.csv, .json    the transition table (`lsopa table`), one row per pair

A make or Snakemake target costs tens of microseconds to plan (a stat of each file it names, the
rule search, a line printed), so 999,000 pairs as targets take minutes to plan before one runs.
The pairs are therefore cut into parts, in file order (MIN_PART_PAIRS pairs each, at most
MAX_PARTS parts): one target per part, after every ingest, run by one `lsopa part` call that
takes its pairs one by one through `lsopa chain`'s steps in one process (pipeline.run_part). The
planning is linear in the pairs file and writes one file per part. A pair whose chain.json
records the config its stages read now and the files as they are now is kept without reading an
artifact; any other pair keeps each artifact whose stage's config and inputs did not change and
reruns the stages from the first that did. So:

* an edit to one config section reruns every part (its cfg stamp is newer), and in each pair
  only the stages that read the section and those after them;
* a clip whose content changes is ingested again, and the parts that hold it rerun (their
  .pairs file holds a hash over their clips' content, so it changes); in those parts only the
  pairs of that clip do any work;
* a BVH or .time file deleted from OUT: write_parts removes its part's done-stamp and the
  table, so the part runs again and blends that pair (a pair folder deleted from BUILD/pairs
  likewise), then the table;
* a run killed mid-way keeps every pair it finished (their chain.json is current).

A pairs file has one pair a line, `A B` (paths relative to where make runs); blank lines and
`#` comments are ignored. Every path a rule names must be a *portable path* (SAFE_PATH): make
and a shell see these names, and a name such as `` `id`.bvh `` or ``$(shell ...)`` must never
reach either as code, so anything else is refused with one error, in `lsopa pairs` before it
writes a pairs file, and here before a rule is written. Part files are named by their number.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import os
import re
import time
from collections import Counter
from itertools import chain
from pathlib import Path

from .errors import InputError, quote
from .fileio import STALE_S, display_path, read_bounded, sha256_file
from .formats import format_of
from .limits import LIMITS
from .stage_table import STAGES as STAGE_TABLE

STAGES = tuple(s.name for s in STAGE_TABLE)

# The POSIX portable file-name characters and '/': nothing make expands ($ % : # = ;), nothing a
# shell expands or splits on (` $ ; & | < > * ? ' " \ space), nothing a terminal acts on. A
# path must not start with '-' (a command would read it as an option).
SAFE_PATH = re.compile(r"[A-Za-z0-9._/][A-Za-z0-9._/-]*")
SAFE_CHAR = re.compile(r"[A-Za-z0-9._/-]")
SAFE_WORDS = "letters, digits, '.', '_', '-' and '/'; not '-' first"
PAIR_SEPARATOR = "--"      # never inside a clip key (clip_keys), so a pair's name splits one way
# A pair's name as clip_keys and pair_name make it: no '/', no '.', nothing a shell acts on.
PAIR_NAME = re.compile(r"[A-Za-z0-9_]+(?:-[0-9a-f]{8})?--[A-Za-z0-9_]+(?:-[0-9a-f]{8})?")

# At most this many parts (targets) a batch is cut into. make and Snakemake plan 1,000 targets
# in well under a second (each costs tens of microseconds, and Snakemake's job graph grows
# with them), while 1,000 parts still keep 1,000 cores of a cluster busy at once.
MAX_PARTS = 1000
# At least this many pairs a part (but the last, when a batch's count is odd): each part is one
# `lsopa part` process, whose start (Python, numpy, scipy, h5py, the stages' modules) costs
# 1-2 CPU-s here, as much as a third of a short pair's stages; two pairs a part pay it once for
# both, and a batch of 4 pairs or more still has a part for each of 2 cores at any time.
MIN_PART_PAIRS = 2
PARTS = "parts"            # BUILD/parts/<n>.pairs and <n>.done
TABLE = "transitions.csv"  # OUT/transitions.csv and .json, the table both engines make last
PART_HEADER = "# lsopa batch part: `A B NAME` a line; `inputs` is a hash of the part's clips' content"


def check_path(path, what: str = "clip path", where: str | None = None, line: int | None = None) -> str:
    """`path` as text if it is a portable path (SAFE_PATH), else one InputError: at `where`:`line`
    (a pairs file) naming the path, or at the path itself; the characters shown escaped."""
    text = path if isinstance(path, str) else os.fsdecode(path)
    if not SAFE_PATH.fullmatch(text):
        shown = display_path(text)
        bad = sorted({c for c in text if not SAFE_CHAR.fullmatch(c)})
        named = f"{what} {quote(text)}" if where is not None else what
        detail = ", ".join(quote(c) for c in bad) if bad else "a leading '-'"
        raise InputError(f"{named} has characters make or a shell would act on ({detail}); rename it "
                         f"(allowed: {SAFE_WORDS})", where if where is not None else shown, line)
    return text


def read_pairs(path) -> list[tuple[str, str]]:
    """The pairs of a pairs file, in order; every path portable (check_path), no pair twice.
    Linear in the file's size (each distinct path is checked once); a FIFO, a device or a file
    over LIMITS.pairs_bytes is refused."""
    path = os.fsdecode(path)
    data = read_bounded(path, LIMITS.pairs_bytes, "pairs file")
    # Bytes that are not UTF-8 stay as escapes and fail check_path with their line.
    text = data.decode("utf-8", errors="surrogateescape")
    pairs, clips = _pairs_as_written(text)
    if pairs and all(SAFE_PATH.fullmatch(c) for c in clips) and len(set(pairs)) == len(pairs):
        return pairs
    return _read_pairs_by_line(text, path)


def _pairs_as_written(text: str) -> tuple[list[tuple[str, str]], set[str]]:
    """The pairs and clips of a pairs file laid out as `lsopa pairs` writes it (comment lines
    first, then `A B` lines of one space and a newline each), found without a Python loop over
    its lines; no pairs for any other layout (then each line is read in turn, and an error names
    its line)."""
    body = text
    while body.startswith("#"):
        body = body.partition("\n")[2]
    if "#" in body:
        return [], set()
    tokens = body.split()
    pairs = list(zip(tokens[0::2], tokens[1::2]))
    if "\n".join(map(" ".join, pairs)) + "\n" != body:
        return [], set()
    return pairs, set(tokens)


def _read_pairs_by_line(text: str, path: str) -> list[tuple[str, str]]:
    pairs: dict[tuple[str, str], None] = {}          # in order, and a set to find a pair twice
    checked: set[str] = set()
    for number, line in enumerate(text.split("\n"), 1):
        if "#" in line:
            line = line.split("#", 1)[0]
        fields = line.split()
        if not fields:
            continue
        if len(fields) != 2:
            raise InputError(f"expected two clip paths 'A B', got {len(fields)} fields", path, number)
        for field in fields:
            if field not in checked:
                check_path(field, "clip path", path, number)
                checked.add(field)
        pair = (fields[0], fields[1])
        if pair in pairs:
            raise InputError(f"pair '{fields[0]} {fields[1]}' is listed twice", path, number)
        pairs[pair] = None
    if not pairs:
        raise InputError("no pairs in the file", path)
    return list(pairs)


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
    """The content hash of what ingest reads for `clip` (its file and companion), one line each."""
    parts = []
    for f in clip_files(clip):
        try:
            parts.append(f"{sha256_file(f)}  {f}")
        except OSError as e:
            raise InputError(f"cannot read it: {e.strerror or e}", display_path(f)) from None
    return "\n".join(parts) + "\n"


def _write_if_changed(path: Path, text: str) -> bool:
    """Write `text` to `path` unless it holds it already; whether it wrote. The text goes to a
    temp file of this process's (two planners in one build folder never share one), renamed
    over `path`. Not synced to disk: a planning file a crash lost or cut short differs from
    what the next plan writes, so that plan writes it again (at worst a part runs again and
    keeps every pair it has), and 2,000 syncs would cost seconds."""
    try:
        if path.read_text(encoding="utf-8", errors="surrogateescape") == text:
            return False
    except OSError:
        pass
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8", errors="surrogateescape", newline="\n")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return True


def _remove_stale(entries) -> None:
    """Remove the temp files a killed planner left (_write_if_changed's, older than STALE_S)
    among the os.scandir `entries` of a folder."""
    now = time.time()
    for e in entries:
        if e.name.startswith(".") and e.name.endswith(".tmp"):
            with contextlib.suppress(OSError):
                if now - e.stat().st_mtime > STALE_S:
                    os.unlink(e.path)


def write_input_stamps(clips, keys: dict, build: str) -> dict[str, str]:
    """BUILD/inputs/<key>.sha256 per clip, rewritten only when its content hash changed: the
    ingest rules depend on the stamp, so a clip replaced by another with an older mtime
    (`cp -p`) reruns, and a clip only touched does not. Returns each clip's input_digest."""
    folder = Path(build) / "inputs"
    folder.mkdir(parents=True, exist_ok=True)
    _remove_stale(os.scandir(folder))
    digests = {}
    for clip in clips:
        digests[clip] = input_digest(clip)
        _write_if_changed(folder / f"{keys[clip]}.sha256", digests[clip])
    return digests


def part_count(n_pairs: int) -> int:
    """Parts a batch of `n_pairs` is cut into: MIN_PART_PAIRS pairs a part up to MAX_PARTS
    parts, then MAX_PARTS parts of as equal sizes as can be (they differ by one pair at most)."""
    return max(1, min(math.ceil(n_pairs / MIN_PART_PAIRS), MAX_PARTS))


def part_size(n_pairs: int) -> int:
    """The most pairs a part of such a batch holds."""
    return math.ceil(n_pairs / part_count(n_pairs))


def part_slice(n_pairs: int, n: int) -> slice:
    """Which pairs (in file order) part `n` holds: MIN_PART_PAIRS each (the last the rest) up
    to MAX_PARTS parts, then equal shares."""
    parts = part_count(n_pairs)
    if parts < MAX_PARTS:
        return slice(n * MIN_PART_PAIRS, (n + 1) * MIN_PART_PAIRS)
    return slice(n * n_pairs // parts, (n + 1) * n_pairs // parts)


def write_parts(pairs, keys: dict, digests: dict, build: str, out: str) -> int:
    """BUILD/parts/<n>.pairs for n = 0, 1, ... part_count(len(pairs)) - 1 (the pairs in file
    order, part_slice), each rewritten only when its content changes; returns the number of parts.

    A part file is `inputs <hash>` (over the input_digest of every clip its pairs use) and a
    line `A B NAME` per pair (NAME = pair_name of the clips' keys), so a clip whose content
    changes changes exactly the part files that use it. The done-stamp (<n>.done) of a part
    one of whose outputs is gone (OUT/NAME.bvh, its .time, or the pair's folder in
    BUILD/pairs) is removed, and the table (OUT/TABLE and its JSON, which lists that pair), so
    the engine runs that part again and then the table (Snakemake does not remake a missing
    file whose consumers are up to date). Each folder is listed once."""
    folder = Path(build) / PARTS
    folder.mkdir(parents=True, exist_ok=True)
    entries = list(os.scandir(folder))
    _remove_stale(entries)
    done = {e.name for e in entries if e.name.endswith(".done")}
    present = set()
    if done:
        for where, prefix in ((Path(out), ""), (Path(build) / "pairs", "dir:")):
            if where.is_dir():
                present.update(prefix + e.name for e in os.scandir(where))
    # Each clip's content hash once.
    clip_hash = {c: hashlib.sha256(d.encode("utf-8", "surrogateescape")).digest() for c, d in digests.items()}
    n_parts = part_count(len(pairs))
    redo = False
    for n in range(n_parts):
        chunk = pairs[part_slice(len(pairs), n)]
        inputs = hashlib.sha256(b"".join(map(clip_hash.__getitem__, sorted(set(chain.from_iterable(chunk))))))
        text = (f"{PART_HEADER}\ninputs {inputs.hexdigest()}\n"
                + "".join([f"{a} {b} {keys[a]}{PAIR_SEPARATOR}{keys[b]}\n" for a, b in chunk]))
        _write_if_changed(folder / f"{n}.pairs", text)
        if f"{n}.done" in done and not all(f"{name}.bvh" in present and f"{name}.bvh.time" in present
                                           and f"dir:{name}" in present
                                           for name in (pair_name(keys[a], keys[b]) for a, b in chunk)):
            (folder / f"{n}.done").unlink(missing_ok=True)
            redo = True
    if redo:      # the table lists a pair that is gone: it is remade after the part
        for table in (Path(out) / TABLE, (Path(out) / TABLE).with_suffix(".json")):
            table.unlink(missing_ok=True)
    return n_parts


def read_part(path) -> list[tuple[str, str, str]]:
    """The (A, B, NAME) of a part file, in order; a line that is not what write_parts writes is
    one InputError (NAME becomes file names under BUILD and OUT: it must be a pair's name)."""
    path = os.fsdecode(path)
    text = read_bounded(path, LIMITS.pairs_bytes, "part file").decode("utf-8", errors="surrogateescape")
    pairs = []
    for number, line in enumerate(text.split("\n"), 1):
        fields = line.split()
        if not fields or fields[0].startswith("#") or (len(fields) == 2 and fields[0] == "inputs"):
            continue
        if len(fields) != 3 or not PAIR_NAME.fullmatch(fields[2]):
            raise InputError("not a line of a part file (A B NAME; `lsopa batch-rules` writes them)", path, number)
        pairs.append((check_path(fields[0], "clip path", path, number),
                      check_path(fields[1], "clip path", path, number), fields[2]))
    if not pairs:
        raise InputError("no pairs in the part file", path)
    return pairs


def plan(pairs_path: str, build: str, out: str) -> tuple[list[tuple[str, str]], dict, int]:
    """What both engines plan from a pairs file: its pairs, each clip's key, and the number of
    parts, with the input stamps and the part files written (write_input_stamps, write_parts)."""
    pairs = read_pairs(pairs_path)
    clips = sorted({c for pair in pairs for c in pair})
    keys = clip_keys(clips)
    digests = write_input_stamps(clips, keys, build)
    return pairs, keys, write_parts(pairs, keys, digests, build, out)


def make_rules(pairs_path: str, config: str, build: str = "build", out: str = "out/batch",
               lsopa: str = "lsopa", stamps: bool = True) -> str:
    """The make rules of a pairs file (and, with `stamps`, the input stamps and part files they
    depend on). Their size grows with the clips and the parts, not with the pairs."""
    for value, what in ((pairs_path, "pairs file path"), (config, "--config path"), (build, "--build folder"), (out, "--out folder")):
        check_path(value, what)
    if stamps:
        pairs, key, n_parts = plan(pairs_path, build, out)
    else:
        pairs = read_pairs(pairs_path)
        key = clip_keys(sorted({c for pair in pairs for c in pair}))
        n_parts = part_count(len(pairs))
    clips = sorted(key)
    cfg, q = f"{build}/cfg", f"'{config}'"
    # Each temp name holds the shell's PID ($$$$ in make is $$ in the shell): two make runs in
    # one build folder never write the same temp file.
    lines = [f"# generated by `lsopa batch-rules {pairs_path}`: do not edit", "",
             # No built-in implicit rules: make would try each on every target.
             "MAKEFLAGS += --no-builtin-rules", ".SUFFIXES:", ""]
    for stage in STAGES:
        lines += [f"{cfg}/{stage}.json: {config} FORCE", "\t@mkdir -p $(@D)",
                  f"\t@{lsopa} config --stage {stage} --config {q} > $@.$$$$.tmp || "
                  "{ rm -f $@.$$$$.tmp; exit 1; }; "
                  "if cmp -s $@.$$$$.tmp $@; then rm $@.$$$$.tmp; else mv $@.$$$$.tmp $@; fi", ""]
    lines += [f"CLIP_{key[c]} := {c}" for c in clips] + [""]
    parts = f"{build}/{PARTS}"
    lines += [
        f"{build}/clips/%.h5: {build}/inputs/%.sha256 {cfg}/ingest.json", "\t@mkdir -p $(@D)",
        f"\t{lsopa} ingest '$(CLIP_$*)' -o '$@' --config {q} --time-file '$@.time'", "",
        "BATCH_CLIPS := \\"] + [f" {build}/clips/{key[c]}.h5 \\" for c in clips] + ["", "batch-ingest: $(BATCH_CLIPS)", ""]
    # A part waits for every ingest (order-only: a clip ingested again reruns only the parts
    # whose .pairs file its new content changed).
    lines += [
        f"{parts}/%.done: {parts}/%.pairs " + " ".join(f"{cfg}/{stage}.json" for stage in STAGES) + " | batch-ingest",
        f"\t{lsopa} part '$<' --build '{build}' --out '{out}' --config {q} --time-files -o '$@'", ""]
    table = f"{out}/{TABLE}"
    lines += ["BATCH_PARTS := \\"] + [f" {parts}/{n}.done \\" for n in range(n_parts)] + [""]
    lines += [f"{table}: $(BATCH_PARTS)",
              f"\t{lsopa} table '{pairs_path}' --build '{build}' --out '{out}' -o '$@'", "",
              f"batch: {table}", "", ".PHONY: batch batch-ingest FORCE", "FORCE:", ""]
    return "\n".join(lines)
