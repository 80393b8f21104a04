"""CMU Acclaim ASF/AMC reader -> :class:`Skeleton` / :class:`Motion` (BVH-like joints).

The skeleton is the one the CMU MotionBuilder BVH conversions use: one joint per ASF bone plus the
root, parents before children (depth first along ``:hierarchy``), joint names = ASF bone names.
A joint sits at the start of its bone, so its OFFSET is its parent bone's vector
(``direction * length``; the root's children get the root ``position``) and a leaf's End Site is
its own bone vector. Local rotation of bone b: ``L = C M C^-1`` with C its ``axis`` rotation and M
its frame's dof angles, both extrinsic in the listed axis order (scipy lowercase). Lengths stay in
the ASF unit; ``unit_cm = 2.54 / (:units length)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import rotation
from ..errors import InputError
from ..fileio import read_text
from . import MAX_VALUE, is_count, is_plain_number, parse_numbers
from .cmu_rates import amc_rate
from ..skeleton import Motion, Skeleton

ROOT_CHANNELS = ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation")
JOINT_CHANNELS = ("Zrotation", "Yrotation", "Xrotation")
ROTATION_DOFS = ("rx", "ry", "rz")
ROOT_DOFS = ("TX", "TY", "TZ", "RX", "RY", "RZ")


@dataclass
class _Bone:
    name: str
    line: int
    direction: np.ndarray | None = None   # [3] unit vector, global rest frame
    length: float | None = None
    axis: np.ndarray = field(default_factory=lambda: np.zeros(3))  # [3] angles, ASF angle unit
    axis_order: str = "XYZ"
    dofs: tuple[str, ...] = ()


@dataclass
class Asf:
    """Parsed ASF: bones by name, the root definition and the hierarchy (children lists)."""
    path: str
    bones: dict[str, _Bone]
    children: dict[str, list[str]]
    root_order: tuple[str, ...] = ROOT_DOFS
    root_axis: str = "XYZ"
    root_position: np.ndarray = field(default_factory=lambda: np.zeros(3))     # [3]
    root_orientation: np.ndarray = field(default_factory=lambda: np.zeros(3))  # [3]
    length_unit: float = 1.0
    angle_deg: bool = True


def _lines(path: Path):
    """(1-based line number, tokens) of every non-empty line, ``#`` comments removed, CRLF or LF."""
    text, _ = read_text(path)
    for i, raw in enumerate(text.splitlines(), 1):
        tokens = raw.split("#", 1)[0].split()
        if tokens:
            yield i, tokens


def _floats(tokens, n: int, what: str, path, line: int) -> np.ndarray:
    """Exactly n finite numbers from tokens, else InputError naming what was expected."""
    if len(tokens) != n:
        raise InputError(f"expected {n} values for {what}, got {len(tokens)}", str(path), line)
    try:
        values = np.array([float(t) if is_plain_number(t) else float("x") for t in tokens])
    except ValueError:
        raise InputError(f"expected numbers for {what}, got {' '.join(tokens)!r}", str(path), line) from None
    if not np.all(np.isfinite(values)):
        raise InputError(f"non-finite value for {what}: {' '.join(tokens)!r}", str(path), line)
    if np.any(np.abs(values) > MAX_VALUE):
        raise InputError(f"{what} {' '.join(tokens)} is beyond any sane size (at most {MAX_VALUE:g} "
                         "in magnitude)", str(path), line)
    return values


def _axis_order(token: str, path, line: int) -> str:
    order = token.upper()
    if sorted(order) != ["X", "Y", "Z"]:
        raise InputError(f"expected an axis order like XYZ, got {token!r}", str(path), line)
    return order


def parse_asf(path: str | Path) -> Asf:
    """Parse an ASF file (any section order; unknown sections and bone keys are ignored)."""
    path = Path(path)
    asf = Asf(str(path), {}, {})
    section, bone, hier_lines = None, None, {}
    for line, tok in _lines(path):
        key = tok[0].lower()
        if key.startswith(":"):
            section, rest = key, tok[1:]
            if section == ":units" and rest:   # tolerate ":units length 0.45" on one line
                tok, key = rest, rest[0].lower()
            else:
                continue
        if section == ":units":
            if key == "length":
                asf.length_unit = float(_floats(tok[1:], 1, "units length", path, line)[0])
                if asf.length_unit <= 0:
                    raise InputError("units length must be positive", str(path), line)
            elif key == "angle":
                if len(tok) != 2 or tok[1].lower() not in ("deg", "rad"):
                    raise InputError("expected 'angle deg' or 'angle rad'", str(path), line)
                asf.angle_deg = tok[1].lower() == "deg"
        elif section == ":root":
            if key == "order":
                asf.root_order = tuple(t.upper() for t in tok[1:])
                bad = [t for t in asf.root_order if t not in ROOT_DOFS]
                if bad or len(set(asf.root_order)) != len(asf.root_order):
                    raise InputError(f"expected root order from {' '.join(ROOT_DOFS)}, got "
                                     f"{' '.join(tok[1:])!r}", str(path), line)
            elif key == "axis":
                asf.root_axis = _axis_order(tok[1] if len(tok) > 1 else "", path, line)
            elif key == "position":
                asf.root_position = _floats(tok[1:], 3, "root position", path, line)
            elif key == "orientation":
                asf.root_orientation = _floats(tok[1:], 3, "root orientation", path, line)
        elif section == ":bonedata":
            bone = _bone_line(asf, bone, key, tok, path, line)
        elif section == ":hierarchy":
            if key not in ("begin", "end"):
                hier_lines[tok[0]] = line
                asf.children.setdefault(tok[0], []).extend(tok[1:])
    if bone is not None:
        raise InputError(f"bone '{bone.name}' has no 'end'", str(path), bone.line)
    _check_asf(asf, hier_lines)
    return asf


def _bone_line(asf: Asf, bone: _Bone | None, key: str, tok, path, line: int) -> _Bone | None:
    """Apply one :bonedata line; returns the bone being read (None between begin/end blocks)."""
    if key == "begin":
        if bone is not None:
            raise InputError(f"expected 'end' of bone '{bone.name}' before 'begin'", str(path), line)
        return _Bone("", line)
    if bone is None:
        raise InputError(f"expected 'begin' before bone data, got {tok[0]!r}", str(path), line)
    if key == "end":
        given = {"name": bone.name or None, "direction": bone.direction, "length": bone.length}
        missing = [what for what, value in given.items() if value is None]
        if missing:
            raise InputError(f"bone starting here has no '{missing[0]}'", str(path), bone.line)
        if bone.name in asf.bones or bone.name == "root":
            raise InputError(f"bone '{bone.name}' defined twice", str(path), bone.line)
        asf.bones[bone.name] = bone
        return None
    if key == "name":
        if len(tok) != 2:
            raise InputError("expected one bone name (without spaces)", str(path), line)
        bone.name = tok[1]
    elif key == "direction":
        bone.direction = _floats(tok[1:], 3, f"direction of bone '{bone.name}'", path, line)
    elif key == "length":
        bone.length = float(_floats(tok[1:], 1, f"length of bone '{bone.name}'", path, line)[0])
    elif key == "axis":
        bone.axis = _floats(tok[1:4], 3, f"axis of bone '{bone.name}'", path, line)
        bone.axis_order = _axis_order(tok[4] if len(tok) == 5 else "", path, line)
    elif key == "dof":
        bone.dofs = tuple(t.lower() for t in tok[1:])
        bad = [d for d in bone.dofs if d not in ROTATION_DOFS]
        if bad:
            # tx ty tz l (translating / stretching bones) cannot be expressed as a BVH joint rotation.
            raise InputError(f"unsupported dof {' '.join(bad)} on bone '{bone.name}' (only rx ry rz "
                             "are supported on non-root bones)", str(path), line)
        if len(set(bone.dofs)) != len(bone.dofs):
            raise InputError(f"repeated dof on bone '{bone.name}'", str(path), line)
    return bone


def _check_asf(asf: Asf, hier_lines: dict[str, int]) -> None:
    path = asf.path
    if not asf.bones:
        raise InputError("no bones in :bonedata", path)
    if "root" not in asf.children:
        raise InputError("no :hierarchy line for 'root'", path)
    for parent, kids in asf.children.items():
        for name in [parent, *kids]:
            if name != "root" and name not in asf.bones:
                raise InputError(f"unknown bone '{name}' in :hierarchy", path, hier_lines[parent])
    for bone in asf.bones.values():
        if bone.length < 0:
            raise InputError(f"bone '{bone.name}' has a negative length", path, bone.line)


def asf_skeleton(asf: Asf) -> Skeleton:
    """BVH-like Skeleton of an ASF (see module doc); joint 0 is the root."""
    names, parents, seen = [], [], set()
    stack = [("root", -1)]
    while stack:                      # depth first, children in :hierarchy order
        name, parent = stack.pop()
        if name in seen:
            raise InputError(f"bone '{name}' appears twice in :hierarchy", asf.path)
        seen.add(name)
        names.append(name)
        parents.append(parent)
        me = len(names) - 1
        stack.extend((kid, me) for kid in reversed(asf.children.get(name, [])))
    missing = [b for b in asf.bones if b not in seen]
    if missing:
        raise InputError(f"bone '{missing[0]}' is not in :hierarchy", asf.path, asf.bones[missing[0]].line)
    vectors = {b.name: b.direction * b.length for b in asf.bones.values()}
    vectors["root"] = asf.root_position
    offsets = np.zeros((len(names), 3))
    for j in range(1, len(names)):
        offsets[j] = vectors[names[parents[j]]]
    has_child = {p for p in parents if p >= 0}
    end_sites = {j: vectors[n].copy() for j, n in enumerate(names) if j not in has_child and j > 0}
    channels = [ROOT_CHANNELS] + [JOINT_CHANNELS] * (len(names) - 1)
    return Skeleton(names, np.array(parents), offsets, channels, end_sites, 2.54 / asf.length_unit)


def default_asf_path(amc_path: str | Path) -> Path:
    """``NN.asf`` next to ``NN_MM.amc`` (the CMU naming)."""
    amc_path = Path(amc_path)
    return amc_path.with_name(amc_path.stem.split("_")[0] + ".asf")


def load_asfamc(amc_path: str | Path, asf_path: str | Path | None = None, fps: float = 120.0) -> Motion:
    """Read an AMC take with its ASF skeleton: Motion with rotations [F, J, 3, 3], root_positions [F, 3]."""
    amc_path = Path(amc_path)
    if asf_path is None:
        asf_path = default_asf_path(amc_path)
        if not asf_path.is_file():
            raise InputError(f"no ASF skeleton for this AMC: looked for {asf_path}", str(amc_path))
    elif not Path(asf_path).is_file():
        raise InputError("ASF file not found", str(asf_path))
    if not fps > 0:
        raise InputError(f"fps must be positive, got {fps}", str(amc_path))
    asf = parse_asf(asf_path)
    skeleton = asf_skeleton(asf)
    values, amc_deg = _parse_amc(amc_path, asf)
    rotations, root_positions = _amc_rotations(asf, skeleton, values, amc_deg)
    return Motion(skeleton, rotations, root_positions, float(fps))


def read(path: str, *, companion: str | None = None, fps: float | None = None) -> tuple[Motion, dict]:
    """The registry's reader (:class:`lsopa_cli.formats.Format`): the AMC with its ASF
    (``companion``, default :func:`default_asf_path`); without ``fps``, the CMU rate of the trial."""
    notes = []
    if fps is None:
        fps, note = amc_rate(path)
        notes.append(note)
    return load_asfamc(path, companion, fps=fps), {"notes": notes}


def read_parents(path: str) -> tuple[int, ...]:
    """The skeleton's parents list from the ASF next to the AMC alone."""
    return tuple(int(p) for p in asf_skeleton(parse_asf(default_asf_path(path))).parents)


def _parse_amc(path: Path, asf: Asf) -> tuple[dict[str, np.ndarray], bool]:
    """Per bone with an AMC line (root included): values [F, n_dofs] (file angle unit), and deg?"""
    ndof = {"root": len(asf.root_order)} | {n: len(b.dofs) for n, b in asf.bones.items() if b.dofs}
    text, _ = read_text(path)
    regular = _parse_regular_amc(text, ndof, asf.angle_deg)
    if regular is not None:
        return regular
    return _parse_amc_lines(path, asf, ndof, text)


def _parse_regular_amc(text: str, ndof: dict[str, int], deg: bool):
    """The common case in bulk: frames numbered 1, 2, .. (or from any n), each with the same
    bone lines in the same order as the first, nothing else between them, values one space
    apart. Returns what _parse_amc returns, or None for any other file (and for any bad value),
    which _parse_amc_lines then reads line by line, with its errors (and the same values).

    After the header, every check is on whole arrays of the text's bytes (C loops, no Python
    loop over lines or numbers): only digits, signs, points, letters, single spaces and line
    breaks; every line's spaces those of its place in the frame (none on the frame line,
    n_dofs on a bone's, so it holds exactly its values); line i of every frame starting with
    its bone's name; the frame lines counting up by one. The names are then blanked out and
    every number read by one numpy parse (formats.parse_numbers).
    """
    pos = 0
    while True:  # the header: comments, :KEYWORDS, blank lines, up to the first frame number
        end = text.find("\n", pos)
        end = len(text) if end < 0 else end
        s = text[pos:end].strip()
        if is_count(s):
            break
        if s and s[0] == ":":
            deg = {":DEGREES": True, ":RADIANS": False}.get(s.upper(), deg)
        elif s and s[0] != "#":
            return None
        if end == len(text):
            return None
        pos = end + 1
    end = len(text)
    while end > pos and text[end - 1].isspace():   # the trailing line ends (no rstrip: no copy)
        end -= 1
        if len(text) - end > 1000:
            return None                             # a long blank tail: the line path reads it
    if not text.isascii():   # (O(1) on a str) a header comment may be non-ASCII; the frames may not
        text, pos, end = text[pos:end], 0, end - pos
        if not text.isascii():
            return None
    # Indices below are into the whole text (no copy of the frames as a str or bytes of their own).
    b = np.frombuffer(text.encode("ascii"), dtype=np.uint8)[:end]
    ws = pos + np.flatnonzero(b[pos:] <= 32)              # where the spaces and line ends are
    ws_bytes = b[ws]                                      # (a gather by index: faster than by mask)
    ends = ws[ws_bytes == 10]                             # the line breaks
    crlf = ends.size > 0 and b[ends[0] - 1] == 13         # CR LF (as CMU writes them) or LF alone
    starts = np.r_[pos, ends + 1]                         # each line's first byte
    stops = np.r_[ends - crlf, end]                       # and its end (before CR LF)
    k = next((i for i in range(1, starts.size) if is_count(text[starts[i]:stops[i]])), starts.size)
    layout = [text[starts[i]:stops[i]].split(" ", 1)[0] for i in range(1, k)]
    if sorted(layout) != sorted(ndof) or starts.size % k:
        return None
    n_frames = starts.size // k
    width = [ndof[name] for name in layout]
    # Every byte below '!' in order: a frame is its line end, then per bone line n_dofs spaces
    # and a line end, CR LF or LF as the first. So no tab or other control character, no
    # doubled, leading or trailing space, no blank line, and each line holds its place's count.
    eol = [13, 10] if crlf else [10]
    frame = eol + [c for n in width for c in [32] * n + eol]
    if not np.array_equal(ws_bytes, np.tile(np.array(frame, np.uint8), n_frames)[:-len(eol)]):
        return None
    first = int(text[pos:stops[0]])
    frames = zip(starts[0::k].tolist(), stops[0::k].tolist())
    if [text[i:j] for i, j in frames] != [str(f) for f in range(first, first + n_frames)]:
        return None
    # Line p of every frame starts with bone p's name and then a space (the only spaces are the
    # n_dofs of the line, so its first token is the name): one gather of all those bytes,
    # compared with the frame's names end to end; they are then blanked in a copy (a scatter:
    # faster than dropping them by a gather) and the numbers read in one pass.
    size = np.array([len(name) + 1 for name in layout])
    at = np.repeat(starts.reshape(n_frames, k)[:, 1:], size, axis=1)   # [F, sum(size)] line starts
    at += np.concatenate([np.arange(n) for n in size])                 # + the byte's place in "name "
    if b[at].tobytes() != "".join(f"{name} " for name in layout).encode() * n_frames:
        return None
    numbers = b.copy()
    numbers[at] = 32
    flat = parse_numbers(numbers[pos:].tobytes(), n_frames * (1 + sum(width)))
    if flat is None:
        return None
    table = flat.reshape(n_frames, 1 + sum(width))
    edges = np.cumsum([1] + width)
    return {name: table[:, end - n:end] for name, n, end in zip(layout, width, edges[1:])}, deg


def _parse_amc_lines(path: Path, asf: Asf, ndof: dict[str, int], text: str):
    """_parse_amc line by line, for any file the bulk reader does not take: every error."""
    # One pass over the lines, only appending: grouping by bone keeps the numeric work vectorised.
    rec = {n: ([], [], []) for n in ndof}   # bone -> (line numbers, frame index, value tokens)
    counts = {n: [] for n in ndof}
    markers, deg = [], asf.angle_deg
    frame = -1
    for i, raw in enumerate(text.splitlines(), 1):
        s = raw.strip()
        if not s or s[0] == "#":
            continue
        if s[0] == ":":
            if frame >= 0:
                raise InputError(f"expected bone data, got header {s!r} after frame data", str(path), i)
            deg = {":DEGREES": True, ":RADIANS": False}.get(s.upper(), deg)
            continue
        if is_count(s):
            if markers and int(s) != markers[-1][0] + 1:
                raise InputError(f"expected frame number {markers[-1][0] + 1}, got {s}", str(path), i)
            markers.append((int(s), i))
            frame += 1
            continue
        parts = s.split()
        r = rec.get(parts[0])
        if r is None and len(parts) == 1 and parts[0] in asf.bones:
            continue    # a bone without dofs written with no values: nothing to read
        if r is None:
            what = "a frame number or a bone with dofs"
            raise InputError(f"expected {what}, got {parts[0]!r} (not an ASF bone with dofs)", str(path), i)
        if frame < 0:
            raise InputError(f"expected a frame number before data of bone '{parts[0]}'", str(path), i)
        r[0].append(i)
        r[1].append(frame)
        r[2].extend(parts[1:])
        counts[parts[0]].append(len(parts) - 1)
    n_frames = frame + 1
    if n_frames == 0:
        raise InputError("no frames in AMC file", str(path))
    values = {}
    for name, (lines, frames, tokens) in rec.items():
        values[name] = _bone_values(path, name, asf, ndof[name], lines, frames, tokens,
                                    counts[name], markers)
    return values, deg


def _bone_values(path, name, asf, n, lines, frames, tokens, counts, markers) -> np.ndarray:
    """Check one bone's AMC lines (one per frame, n values each) and return values [F, n]."""
    n_frames = len(markers)
    counts = np.asarray(counts)
    bad = np.flatnonzero(counts != n)
    if bad.size:
        dofs = " ".join(asf.root_order) if name == "root" else " ".join(asf.bones[name].dofs)
        k = bad[0]
        raise InputError(f"expected {n} values for bone '{name}' (dof {dofs}), got {counts[k]}",
                         str(path), lines[k])
    frames = np.asarray(frames, dtype=int)
    if len(frames) != n_frames or np.any(frames != np.arange(n_frames)):
        dup = np.flatnonzero(np.diff(frames) == 0)
        if dup.size:
            raise InputError(f"bone '{name}' appears twice in frame {markers[frames[dup[0]]][0]}",
                             str(path), lines[dup[0] + 1])
        present = np.zeros(n_frames, bool)
        present[frames] = True
        f = int(np.flatnonzero(~present)[0])
        raise InputError(f"frame {markers[f][0]} has no line for bone '{name}'", str(path), markers[f][1])
    try:
        flat = np.array(tokens, dtype=np.float64)
    except ValueError:
        k = next(k for k, t in enumerate(tokens) if not _is_float(t))
        raise InputError(f"expected a number for bone '{name}', got {tokens[k]!r}",
                         str(path), lines[k // n]) from None
    bad = np.flatnonzero(~np.isfinite(flat))
    if bad.size:
        raise InputError(f"non-finite value {tokens[bad[0]]!r} for bone '{name}'",
                         str(path), lines[bad[0] // n])
    bad = np.flatnonzero(np.abs(flat) > MAX_VALUE)
    if bad.size:
        raise InputError(f"value {tokens[bad[0]]} for bone '{name}' is beyond any sane size (at most "
                         f"{MAX_VALUE:g} in magnitude)", str(path), lines[bad[0] // n])
    return flat.reshape(n_frames, n)


def _is_float(token: str) -> bool:
    try:
        float(token)
        return True
    except ValueError:
        return False


def _conjugate(axis: np.ndarray, order: str, deg: bool, m: np.ndarray) -> np.ndarray:
    """C M C^-1 for M [F, 3, 3], C the extrinsic rotation of the axis angles [3]."""
    c = rotation.matrix_from_euler(order.lower(), axis, degrees=deg)
    return c @ m @ c.T


def _amc_rotations(asf: Asf, skeleton: Skeleton, values: dict[str, np.ndarray], deg: bool):
    """Local rotations [F, J, 3, 3] and root positions [F, 3] from the AMC values."""
    n_frames = values["root"].shape[0]
    rotations = np.tile(np.eye(3), (n_frames, skeleton.n_joints, 1, 1))
    root = values["root"]
    col = {d: k for k, d in enumerate(asf.root_order)}
    root_positions = np.zeros((n_frames, 3))
    for k, d in enumerate(("TX", "TY", "TZ")):
        if d in col:
            root_positions[:, k] = root[:, col[d]]
    # Root rotation: the angles named by `:root axis`, composed in that order (extrinsic).
    order = "".join(a for a in asf.root_axis if "R" + a in col)
    if order:
        angles = root[:, [col["R" + a] for a in order]]
        m = rotation.matrix_from_euler(order.lower(), angles, degrees=deg)
        rotations[:, 0] = _conjugate(asf.root_orientation, asf.root_axis, asf.angle_deg, m)
    for j, name in enumerate(skeleton.names[1:], 1):
        bone = asf.bones[name]
        if not bone.dofs:
            continue   # e.g. lhipjoint: no AMC line, identity rotation
        order = "".join(d[1] for d in bone.dofs)   # dof file order, extrinsic
        m = rotation.matrix_from_euler(order, values[name], degrees=deg)
        rotations[:, j] = _conjugate(bone.axis, bone.axis_order, asf.angle_deg, m)
    return rotations, root_positions
