"""BVH reader and writer <-> :class:`Skeleton` / :class:`Motion`.

Reading: the file is validated line by line first (bvhio hangs on a truncated file and cuts names
with spaces silently), bvhio's ``readAsBvh`` then parses the hierarchy, and the numbers (OFFSETs
and MOTION channel values) come from our own float64 parse, since bvhio keeps float32.
Rotation channels compose as intrinsic rotations in the listed order (scipy UPPERCASE, degrees);
position channels are allowed on the root only and replace its OFFSET.

Writing is our own (bvhio's writer re-derives Euler angles and jumps branches): deterministic
text, values printed with ``precision`` decimals, trailing zeros stripped, no ``-0``.
"""

from __future__ import annotations

import re
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import rotation
from ..errors import InputError
from ..fileio import atomic_write, check_clip_frames, read_text
from . import MAX_FPS, MAX_VALUE, MIN_FPS, is_count, is_plain_number, parse_numbers
from .cmu_rates import FPS_OPTION, amc_rate, cmu_trial
from ..skeleton import POSITION_CHANNELS, ROTATION_CHANNELS, Motion, Skeleton, global_transforms

CHANNEL_NAMES = POSITION_CHANNELS + ROTATION_CHANNELS
_FRAMES = re.compile(r"Frames:\s*(\S+)")
_FRAME_TIME = re.compile(r"Frame\s+Time:\s*(\S+)")


def _bvhio():
    """bvhio, imported on first use (it pulls in glm; `lsopa --version` should not wait for it)."""
    with warnings.catch_warnings():   # bvhio's own 'import glm' deprecation notice is not ours to fix
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        import bvhio
    return bvhio


def __getattr__(name: str):
    if name == "bvhio":     # bvh.bvhio as before the import became lazy
        return _bvhio()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass
class _Header:
    """What the line-by-line validation found: the joints (file order) and the MOTION header."""
    names: list[str]
    parents: list[int]
    offsets: list[np.ndarray]          # [3] each, float64
    channels: list[tuple[str, ...]]
    end_sites: dict[int, np.ndarray]
    n_frames: int
    frame_time: float
    motion_line: int                   # 0-based index of the MOTION line
    motion_start: int                  # 0-based index of the first line after "Frame Time"
    canonical: bool                    # header spelled the way bvhio demands ("Frames: n", ...)


class _Lines:
    """Cursor over the non-empty lines of a file, reporting 1-based line numbers in errors."""

    def __init__(self, lines: list[str], path: str):
        self.lines, self.path, self.i, self.line = lines, path, 0, 0

    def next(self, expected: str) -> list[str]:
        while self.i < len(self.lines):
            self.i += 1
            tokens = self.lines[self.i - 1].split()
            if tokens:
                self.line = self.i
                return tokens
        raise InputError(f"unexpected end of file: expected {expected}", self.path, self.i or None)

    def fail(self, message: str):
        raise InputError(message, self.path, self.line)


def _number(token: str, what: str, cur: _Lines) -> float:
    try:
        if not is_plain_number(token):
            raise ValueError(token)
        value = float(token)
    except ValueError:
        cur.fail(f"expected a number for {what}, got {token!r}")
    if not np.isfinite(value):
        cur.fail(f"non-finite value {token!r} for {what}")
    if abs(value) > MAX_VALUE:
        cur.fail(f"{what} {token} is beyond any sane size (at most {MAX_VALUE:g} in magnitude)")
    return value


def _offset(cur: _Lines, whose: str) -> np.ndarray:
    tok = cur.next(f"OFFSET of {whose}")
    if tok[0] != "OFFSET" or len(tok) != 4:
        cur.fail(f"expected 'OFFSET x y z' for {whose}, got {' '.join(tok)!r}")
    return np.array([_number(t, f"OFFSET of {whose}", cur) for t in tok[1:]])


def _channels(cur: _Lines, name: str, is_root: bool) -> tuple[str, ...]:
    tok = cur.next(f"CHANNELS of joint '{name}'")
    if tok[0] != "CHANNELS" or len(tok) < 2 or not is_count(tok[1]) or int(tok[1]) != len(tok) - 2:
        cur.fail(f"expected 'CHANNELS n name1 .. name_n' for joint '{name}', got {' '.join(tok)!r}")
    channels = tuple(tok[2:])
    bad = [c for c in channels if c not in CHANNEL_NAMES]
    if bad or len(set(channels)) != len(channels):
        cur.fail(f"expected distinct channels from {' '.join(CHANNEL_NAMES)} for joint '{name}', "
                 f"got {' '.join(channels)!r}")
    if not is_root and any(c in POSITION_CHANNELS for c in channels):
        cur.fail(f"unsupported: position channels on non-root joint '{name}'")
    return channels


def _validate(lines: list[str], path: str) -> _Header:
    """Check the whole file's structure and numbers; raise InputError with the line if wrong."""
    cur = _Lines(lines, path)
    if cur.next("HIERARCHY") != ["HIERARCHY"]:
        cur.fail("expected 'HIERARCHY' as the first line")
    h = _Header([], [], [], [], {}, 0, 0.0, 0, 0, True)
    tok = cur.next("ROOT name")
    stack = []    # open joints (their indices)
    keyword = "ROOT"
    while True:
        if tok[0] in ("ROOT", "JOINT") and tok[0] == keyword:
            if len(tok) != 2:
                what = "a name" if len(tok) < 2 else f"a name without spaces, got {' '.join(tok[1:])!r}"
                cur.fail(f"expected {tok[0]} followed by {what} (names with spaces are not supported)")
            j = len(h.names)
            h.names.append(tok[1])
            h.parents.append(stack[-1] if stack else -1)
            if cur.next("'{'") != ["{"]:
                cur.fail(f"expected '{{' alone on the line after {tok[0]} {tok[1]}")
            h.offsets.append(_offset(cur, f"joint '{tok[1]}'"))
            h.channels.append(_channels(cur, tok[1], j == 0))
            stack.append(j)
        elif tok == ["End", "Site"] and stack:
            if cur.next("'{'") != ["{"]:
                cur.fail("expected '{' alone on the line after End Site")
            h.end_sites[stack[-1]] = _offset(cur, f"End Site of '{h.names[stack[-1]]}'")
            if cur.next("'}'") != ["}"]:
                cur.fail("expected '}' closing the End Site")
        elif tok == ["}"] and stack:
            stack.pop()
            if not stack:
                break
        elif tok[0] == "MOTION" and stack:
            cur.fail(f"unbalanced braces: expected '}}' closing joint '{h.names[stack[-1]]}' before MOTION")
        else:
            wanted = "ROOT name" if keyword == "ROOT" else "JOINT name, End Site or '}'"
            cur.fail(f"expected {wanted}, got {' '.join(tok)!r}")
        keyword = "JOINT"
        tok = cur.next("JOINT, End Site or '}'" + (" (unbalanced braces)" if stack else ""))
    tok = cur.next("MOTION")
    if tok == ["}"]:
        cur.fail("unbalanced braces: '}' after the root joint was closed")
    if tok != ["MOTION"]:
        cur.fail(f"expected 'MOTION' after the hierarchy (only one ROOT is supported), got {' '.join(tok)!r}")
    h.motion_line = cur.i - 1
    text = " ".join(cur.next("Frames: n"))
    m = _FRAMES.fullmatch(text)
    if not m or not is_count(m.group(1)) or int(m.group(1)) < 1:
        cur.fail(f"expected 'Frames: n' with n >= 1, got {text!r}")
    h.n_frames, h.canonical = int(m.group(1)), text.startswith("Frames: ")
    frames_line = cur.line
    text = " ".join(cur.next("Frame Time: t"))
    m = _FRAME_TIME.fullmatch(text)
    if not m:
        cur.fail(f"expected 'Frame Time: t', got {text!r}")
    h.frame_time = _number(m.group(1), "Frame Time", cur)
    check_clip_frames(h.n_frames, 1.0 / h.frame_time if h.frame_time > 0 else None, cur.path, frames_line)
    if h.frame_time <= 0:
        cur.fail(f"expected a positive Frame Time, got {m.group(1)}")
    if not MIN_FPS <= 1.0 / h.frame_time <= MAX_FPS:
        cur.fail(f"Frame Time {m.group(1)} s is {1.0 / h.frame_time:.3g} fps; expected {MIN_FPS:g} to "
                 f"{MAX_FPS:g} fps")
    h.canonical = h.canonical and text.startswith("Frame Time: ")
    h.motion_start = cur.i
    return h


def _motion_values(lines: list[str], h: _Header, path: str) -> np.ndarray:
    """The MOTION block as float64 [F, C]: exactly F non-empty lines of C finite numbers."""
    n_channels = sum(len(c) for c in h.channels)
    values = _bulk_motion_values(lines[h.motion_start:], h.n_frames, n_channels)
    if values is not None:
        return values
    rows, numbers = [], []
    for i in range(h.motion_start, len(lines)):
        tokens = lines[i].split()
        if tokens:
            rows.append(i + 1)
            numbers.append(tokens)
    if len(rows) != h.n_frames:
        line = rows[h.n_frames] if len(rows) > h.n_frames else len(lines)
        raise InputError(f"expected {h.n_frames} motion lines (Frames: {h.n_frames}), found "
                         f"{len(rows)}", path, line)
    for line, tokens in zip(rows, numbers):
        if len(tokens) != n_channels:
            raise InputError(f"expected {n_channels} channel values, got {len(tokens)}", path, line)
    try:
        values = np.array(numbers, dtype=np.float64)
    except ValueError:
        for line, tokens in zip(rows, numbers):
            for t in tokens:
                try:
                    float(t)
                except ValueError:
                    raise InputError(f"expected a number, got {t!r}", path, line) from None
        raise
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        f, c = bad[0]
        raise InputError(f"non-finite channel value {numbers[f][c]!r} (column {c + 1})", path, rows[f])
    bad = np.argwhere(np.abs(values) > MAX_VALUE)
    if bad.size:
        f, c = bad[0]
        raise InputError(f"channel value {numbers[f][c]} (column {c + 1}) is beyond any sane size "
                         f"(at most {MAX_VALUE:g} in magnitude)", path, rows[f])
    return values


def _bulk_motion_values(body: list[str], n_frames: int, n_channels: int) -> np.ndarray | None:
    """The common MOTION block in bulk: F lines of C numbers one space apart (as every writer
    we know writes them), read by one numpy parse of the whole block. None for any other block
    and for any bad value: _motion_values then reads it line by line, with its errors, and gives
    the same values (both parse each number to the nearest float64, as float() does).

    The layout is checked on the block's bytes as one array (C loops): the bytes below '!'
    are, in order, C - 1 spaces a row with a line end between rows. So no tab or other control
    character, no blank line and each row C - 1 spaces; since the parse must then find F * C
    numbers, no row has a doubled, leading or trailing space (each would lose it a number)."""
    end = len(body)
    while end and not body[end - 1].strip():
        end -= 1
    if end != n_frames:
        return None
    block = "\n".join(body[:end])
    if not block.isascii():
        return None
    raw = block.encode("ascii")
    b = np.frombuffer(raw, dtype=np.uint8)
    row = np.array([32] * (n_channels - 1) + [10], np.uint8)
    if not np.array_equal(b[np.flatnonzero(b <= 32)], np.tile(row, n_frames)[:-1]):
        return None
    values = parse_numbers(raw, n_frames * n_channels)
    return None if values is None else values.reshape(n_frames, n_channels)


def _bvhio_layout(path: Path, lines: list[str], h: _Header, copy: bool = False):
    """Names, channels and parents of the hierarchy as parsed by bvhio (no keyframes); from a
    normalised copy of the header when the file's own would trip bvhio (or `copy`: a BOM)."""
    bvhio = _bvhio()
    try:
        if h.canonical and not copy:
            container = bvhio.readAsBvh(str(path), loadKeyFrames=False)
        else:   # bvhio needs "Frames: n" / "Frame Time: t": hand it a normalised header copy
            header = lines[:h.motion_line + 1] + [f"Frames: {h.n_frames}", f"Frame Time: {h.frame_time!r}"]
            with tempfile.TemporaryDirectory() as tmp:
                copy = Path(tmp) / "header.bvh"
                copy.write_text("\n".join(header) + "\n", encoding="utf-8")
                container = bvhio.readAsBvh(str(copy), loadKeyFrames=False)
    except Exception as e:    # bvhio raises bare SyntaxError/IndexError with file handles in args
        raise InputError(f"bvhio could not parse the hierarchy: {e.__class__.__name__}: "
                         f"{e.args[0] if e.args else e}", str(path)) from None
    layout = container.Root.layout()
    index = {id(joint): i for joint, i, _ in layout}
    parents = [-1] * len(layout)
    for joint, i, _ in layout:
        for child in joint.Children:
            parents[index[id(child)]] = i
    return [j.Name for j, _, _ in layout], [tuple(j.Channels) for j, _, _ in layout], parents


def _rest_height(skeleton: Skeleton) -> float:
    """Vertical extent (file units) of the rest pose, joints and End Sites."""
    eye = np.tile(np.eye(3), (1, skeleton.n_joints, 1, 1))
    _, pos = global_transforms(skeleton, eye, skeleton.offsets[:1])
    ys = list(pos[0, :, 1]) + [pos[0, j, 1] + e[1] for j, e in skeleton.end_sites.items()]
    return float(max(ys) - min(ys))


def guess_unit_cm(skeleton: Skeleton) -> float:
    """Centimetres per file unit, guessed from the rest skeleton's height (BVH has no unit).

    Measured on the CMU conversions: MotionBuilder 25.7 and 3dsMax 24.3 units (the ASF unit,
    0.45 inch), DAZ 152.7 units (cm: its root path matches the AMC's in cm). A human is 1-2.2 m,
    so: height < 3 -> metres, < 45 -> ASF units (2.54/0.45 cm; 45 units = 2.5 m), < 90 -> inches,
    else cm. Pass ``unit_cm`` explicitly to override.
    """
    height = _rest_height(skeleton)
    if height < 3:
        return 100.0
    if height < 45:
        return 2.54 / 0.45
    if height < 90:
        return 2.54
    return 1.0


def read_bvh(path: str | Path, fps: float | None = None, unit_cm: float | None = None) -> Motion:
    """Read a BVH file: Motion with rotations [F, J, 3, 3], root_positions [F, 3] and the raw
    channel_values [F, C] (float64). ``fps`` overrides 1/Frame Time; ``unit_cm`` overrides the
    guess of :func:`guess_unit_cm`."""
    path = Path(path)
    text, bom = read_text(path, "BVH file")
    lines = text.splitlines()
    h = _validate(lines, str(path))
    values = _motion_values(lines, h, str(path))
    names, channels, parents = _bvhio_layout(path, lines, h, copy=bom)
    if names != h.names or channels != h.channels or parents != h.parents:
        raise InputError("bvhio read the hierarchy differently from the validation "
                         "(unusual syntax?)", str(path))
    skeleton = Skeleton(h.names, np.array(h.parents), np.array(h.offsets), h.channels, h.end_sites)
    skeleton.unit_cm = guess_unit_cm(skeleton) if unit_cm is None else float(unit_cm)
    if not skeleton.unit_cm > 0:
        raise InputError(f"unit_cm must be positive, got {unit_cm}", str(path))
    if fps is None:
        fps = 1.0 / h.frame_time
        # Frame Time is usually a rounded 1/fps (".0083333"): snap to the integer it stands for.
        if abs(fps - round(fps)) <= 1e-4 * fps:
            fps = float(round(fps))
    elif not fps > 0:
        raise InputError(f"fps must be positive, got {fps}", str(path))
    rotations, root_positions = motion_from_channels(skeleton, values)
    return Motion(skeleton, rotations, root_positions, float(fps), channel_values=values)


def read(path: str, *, companion: str | None = None, fps: float | None = None) -> tuple[Motion, dict]:
    """The registry's reader (:class:`lsopa_cli.formats.Format`); a BVH has no companion file."""
    motion = read_bvh(path, fps=fps)
    notes = []
    listed, _ = amc_rate(path)
    if fps is None and cmu_trial(path) is not None and listed == 60.0 and abs(motion.fps - 60.0) > 0.5:
        notes.append(f"the header says {motion.fps:g} fps but CMU recorded trial {Path(path).stem} at "
                     f"60 fps: it will play at {motion.fps / 60:g}x speed unless you give {FPS_OPTION} 60")
    return motion, {"notes": notes}


def read_parents(path: str) -> tuple[int, ...]:
    """The skeleton's parents list from the hierarchy alone (the MOTION block is not parsed)."""
    text, _ = read_text(path, "BVH file")
    return tuple(_validate(text.splitlines(), path).parents)


def _columns(skeleton: Skeleton) -> list[int]:
    """First channel column of each joint in a channel row."""
    starts, c = [], 0
    for ch in skeleton.channels:
        starts.append(c)
        c += len(ch)
    return starts + [c]


def motion_from_channels(skeleton: Skeleton, values: np.ndarray):
    """Local rotations [F, J, 3, 3] and root positions [F, 3] from channel values [F, C]."""
    n_frames = values.shape[0]
    start = _columns(skeleton)
    rotations = np.tile(np.eye(3), (n_frames, skeleton.n_joints, 1, 1))
    by_order: dict[str, list[int]] = {}
    for j in range(skeleton.n_joints):
        if skeleton.rotation_order(j):
            by_order.setdefault(skeleton.rotation_order(j), []).append(j)
    for order, joints in by_order.items():   # one batched call per rotation order
        cols = [start[j] + k for j in joints for k, c in enumerate(skeleton.channels[j])
                if c in ROTATION_CHANNELS]
        angles = values[:, cols].reshape(n_frames * len(joints), len(order))
        mats = rotation.matrix_from_euler(order, angles, degrees=True)
        rotations[:, joints] = mats.reshape(n_frames, len(joints), 3, 3)
    root_positions = np.tile(skeleton.offsets[0], (n_frames, 1))
    for k, c in enumerate(skeleton.channels[0]):
        if c in POSITION_CHANNELS:
            root_positions[:, POSITION_CHANNELS.index(c)] = values[:, k]
    return rotations, root_positions


def channels_from_motion(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray,
                         previous: np.ndarray | None = None) -> np.ndarray:
    """Channel values [F, C] (degrees, file units) for rotations [F, J, 3, 3], root_positions [F, 3].

    Euler angles follow each joint's channel order and are continuous in time: of the two Euler
    solutions (a, b, c) and (a+180, 180-b, c+180) the one nearer the previous frame is taken, and
    unwrapped by multiples of 360. ``previous`` [C] is the channel row before the first frame.
    """
    n_frames = rotations.shape[0]
    start = _columns(skeleton)
    out = np.zeros((n_frames, start[-1]))
    for k, c in enumerate(skeleton.channels[0]):
        if c in POSITION_CHANNELS:
            out[:, k] = root_positions[:, POSITION_CHANNELS.index(c)]
    joints = [j for j in range(skeleton.n_joints) if skeleton.rotation_order(j)]
    full = [j for j in joints if len(skeleton.rotation_order(j)) == 3]
    angles = np.zeros((n_frames, skeleton.n_joints, 3))
    by_order: dict[str, list[int]] = {}
    for j in joints:
        # Fewer than 3 channels: decompose with the missing axes appended (exact when the
        # rotation only turns about the listed axes) and keep the listed angles.
        order = skeleton.rotation_order(j)
        by_order.setdefault(order + "".join(a for a in "XYZ" if a not in order), []).append(j)
    for order3, js in by_order.items():    # one batched call per order (at a gimbal lock: any valid solution)
        mats = rotations[:, js].reshape(-1, 3, 3)
        angles[:, js] = rotation.euler_from_matrix(mats, order3, degrees=True).reshape(n_frames, len(js), 3)
    cols = {j: [start[j] + k for k, c in enumerate(skeleton.channels[j]) if c in ROTATION_CHANNELS]
            for j in joints}
    prev = None
    if previous is not None:
        prev = np.zeros((skeleton.n_joints, 3))
        for j in joints:
            prev[j, :len(cols[j])] = np.asarray(previous, dtype=float)[cols[j]]
    alt = np.zeros(skeleton.n_joints, bool)
    alt[full] = True     # the second solution only exists when all three axes are channels
    angles = _continuous(angles, alt, prev)
    for j in joints:
        out[:, cols[j]] = angles[:, j, :len(cols[j])]
    return out


_SECOND = (np.array([1.0, -1.0, 1.0]), np.array([180.0, 180.0, 180.0]))  # (a, b, c) -> (a+180, 180-b, c+180)


def _step(prev: np.ndarray, a: np.ndarray, b: np.ndarray, alt: np.ndarray) -> np.ndarray:
    """The frame rule: a and b [..., J, 3] unwrapped to prev by multiples of 360, then the one
    of the two nearer prev (L1) where alt, else a."""
    a = a + 360.0 * np.round((prev - a) / 360.0)
    b = b + 360.0 * np.round((prev - b) / 360.0)
    take_b = alt & (np.abs(b - prev).sum(-1) < np.abs(a - prev).sum(-1))
    return np.where(take_b[..., None], b, a)


def _wrapped_l1(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    d = x - y
    return np.abs(d - 360.0 * np.round(d / 360.0)).sum(-1)


def _continuous(angles: np.ndarray, alt: np.ndarray, prev: np.ndarray | None, depth: int = 0) -> np.ndarray:
    """Euler angles [F, J, 3] made continuous by the frame rule (_step) applied frame after
    frame from ``prev`` [J, 3] (None: the first frame is kept as it is).

    The rule's choice of solution depends on the previous frame only modulo 360, so whether
    each frame takes a or b is a chain of two-state maps (keep, flip, or reset to one state),
    solved with cumulative sums; the multiples of 360 then add up along the frames. The result
    is checked against the rule applied to it in one pass; from a frame where rounding made the
    two disagree (a tie, a jump of exactly 180), the rule is applied again from there, so the
    angles are always those of the frame-by-frame rule.
    """
    n = angles.shape[0]
    if n == 0:
        return angles
    sign, shift = _SECOND
    A = angles
    B = A.copy()
    B[:, alt] = A[:, alt] * sign + shift
    if depth >= 8:     # many ties: the plain loop
        out = np.empty_like(A)
        p = prev
        for f in range(n):
            p = A[f] if p is None else _step(p, A[f], B[f], alt)
            out[f] = p
        return out
    # which solution each frame takes, given the previous frame took a (x) or b (y)
    x = alt & (_wrapped_l1(B[1:], A[:-1]) < _wrapped_l1(A[1:], A[:-1]))    # [F-1, J]
    y = alt & (_wrapped_l1(B[1:], B[:-1]) < _wrapped_l1(A[1:], B[:-1]))
    s0 = np.zeros(len(alt), bool) if prev is None else alt & (_wrapped_l1(B[0], prev) < _wrapped_l1(A[0], prev))
    reset = np.vstack([np.ones((1, len(alt)), bool), x == y])               # state set outright
    value = np.vstack([s0[None], x])
    flips = np.cumsum(np.vstack([np.zeros((1, len(alt)), bool), x & ~y]), axis=0)
    frame = np.arange(n)[:, None]
    last = np.maximum.accumulate(np.where(reset, frame, 0), axis=0)        # last reset frame
    state = np.take_along_axis(value, last, 0) ^ ((flips - np.take_along_axis(flips, last, 0)) & 1).astype(bool)
    c = np.where(state[..., None], B, A)
    turns = np.round((c[:-1] - c[1:]) / 360.0)
    k0 = np.zeros_like(c[:1]) if prev is None else np.round((prev - c[:1]) / 360.0)
    out = c + 360.0 * np.cumsum(np.concatenate([k0, turns]), axis=0)
    # check: the rule applied to each frame's predecessor must give the frame itself
    first = A[:1] if prev is None else _step(prev, A[:1], B[:1], alt)
    ruled = np.concatenate([first, _step(out[:-1], A[1:], B[1:], alt)])
    wrong = np.flatnonzero(np.any(ruled != out, axis=(1, 2)))
    if wrong.size:
        f = int(wrong[0])
        out[f] = ruled[f]
        out[f + 1:] = _continuous(A[f + 1:], alt, out[f], depth + 1)
    return out


def _format_rows(values: np.ndarray, precision: int) -> str:
    """Rows of values [R, C] as text: each number fixed-point with ``precision`` decimals, its
    trailing zeros (and then a bare point) stripped, no "-0"; one space between, a newline
    after each row.

    %-formatting every row in one go, then stripping with plain string replaces: every number
    has exactly ``precision`` decimals, so passes of 2^k zeros before a separator -> the
    separator (k descending, each once: any count up to ``precision`` is a sum of distinct
    powers of two, the largest first) strip at most its decimals, never a digit before the
    point (2.4x faster than one pass per decimal). Numbers printing as -0.000 are set to +0
    first. About 3x faster than the earlier three regular-expression passes over the text,
    with the same bytes (tests/formats/test_bvh_writer_bytes.py).
    """
    values = np.array(values, dtype=np.float64, order="C", ndmin=2)   # a copy: -0 fixed in it
    # -x prints as -0.000 iff x rounds to 0 at `precision` decimals: below half a unit of the
    # last decimal; the few within 1e-9 of that edge are decided by printing them.
    half = 0.5 * 10.0 ** -precision
    neg = np.signbit(values)
    mag = np.abs(values)
    values[neg & (mag < half * (1 - 1e-9))] = 0.0
    edge = np.flatnonzero(neg & (np.abs(mag - half) <= half * 1e-9))
    if edge.size:
        flat, zero = values.reshape(-1), "-" + f"{0:.{precision}f}"
        for i in edge:
            if f"{flat[i]:.{precision}f}" == zero:
                flat[i] = 0.0
    row = " ".join([f"%.{precision}f"] * values.shape[1]) + "\n"
    text = "".join([row % tuple(r) for r in values.tolist()])
    if precision > 0:
        # Runs of 2^k zeros before a separator, k from the largest 2^k <= precision down to 0:
        # any count of trailing zeros up to `precision` goes, in one pass per power of two.
        size = 1 << (precision.bit_length() - 1)
        while size:
            zeros = "0" * size
            text = text.replace(zeros + " ", " ").replace(zeros + "\n", "\n")
            size >>= 1
        text = text.replace(". ", " ").replace(".\n", "\n")
    return text


def write_bvh(path: str | Path, skeleton: Skeleton, channel_values: np.ndarray, fps: float,
              precision: int = 6) -> None:
    """Write a BVH file atomically: the skeleton's hierarchy and channel_values [F, C]."""
    values = np.asarray(channel_values, dtype=np.float64)
    start = _columns(skeleton)
    if values.ndim != 2 or values.shape[1] != start[-1] or values.shape[0] < 1:
        raise ValueError(f"channel_values must be [F>=1, {start[-1]}], got {values.shape}")
    if not np.all(np.isfinite(values)) or not fps > 0:
        raise ValueError("channel values must be finite and fps positive")
    for name in skeleton.names:
        if not name or any(ch.isspace() for ch in name):
            raise ValueError(f"joint name {name!r} cannot be written to BVH (empty or has spaces)")
    def vec(v) -> str:
        return _format_rows(v, precision)

    children = {j: [] for j in range(skeleton.n_joints)}
    for j, p in enumerate(skeleton.parents):
        if p >= 0:
            children[int(p)].append(j)
    out, order = ["HIERARCHY\n"], []

    def joint(j: int, depth: int) -> None:
        pad = "\t" * depth
        order.append(j)
        out.append(f"{pad}{'ROOT' if depth == 0 else 'JOINT'} {skeleton.names[j]}\n{pad}{{\n")
        out.append(f"{pad}\tOFFSET " + vec(skeleton.offsets[j]))
        ch = skeleton.channels[j]
        out.append(f"{pad}\tCHANNELS {len(ch)}" + "".join(" " + c for c in ch) + "\n")
        for k in children[j]:
            joint(k, depth + 1)
        if j in skeleton.end_sites:
            site = vec(skeleton.end_sites[j])
            out.append(f"{pad}\tEnd Site\n{pad}\t{{\n{pad}\t\tOFFSET {site}{pad}\t}}\n")
        out.append(f"{pad}}}\n")

    joint(int(np.flatnonzero(skeleton.parents < 0)[0]), 0)
    if len(order) != skeleton.n_joints:
        raise ValueError("skeleton must have exactly one root")
    # Nested writing is depth first; permute columns in case the skeleton was in another order.
    cols = [c for j in order for c in range(start[j], start[j + 1])]
    out.append(f"MOTION\nFrames: {values.shape[0]}\nFrame Time: {1.0 / fps!r}\n")
    out.append(_format_rows(values[:, cols], precision))
    with atomic_write(path, "w") as f:
        f.write("".join(out))
