"""The exceptions the CLI turns into a clean one-line message: bad input, and a stop signal."""

import re
from dataclasses import dataclass

from .limits import LIMITS

MAX_TOKEN = 80   # an error line quotes at most this much of any one token

# Characters a terminal acts on rather than shows: C0 and C1 controls (ESC starts clear-screen and
# clipboard-write sequences, CR rewrites the line), DEL, the bidirectional overrides that reorder
# what is shown, and the lone surrogates Python keeps for the bytes of a non-UTF-8 file name.
_UNSAFE = re.compile("[\x00-\x1f\x7f-\x9f\u202a-\u202e\u2066-\u2069\ud800-\udfff]")


def _escape(ch: str) -> str:
    code = ord(ch)
    if 0xDC80 <= code <= 0xDCFF:        # a file name's undecodable byte (surrogateescape)
        return f"\\x{code - 0xDC00:02x}"
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def printable(text) -> str:
    """`text` safe to print: every character a terminal would act on becomes a backslash escape
    (ESC -> \\x1b), so names, paths and attributes read from files only ever show."""
    return _UNSAFE.sub(lambda m: _escape(m.group(0)), str(text))


def quote(value, limit: int | None = None) -> str:
    """repr(value) for an error message, cut to its first `limit` characters (LIMITS.quote_chars):
    a value can be a megabyte (or an expanded YAML bomb), the message stays a line."""
    limit = LIMITS.quote_chars if limit is None else limit
    if isinstance(value, (list, tuple, dict)) and len(value) > limit:
        return f"a {type(value).__name__} of {len(value)} items"   # no repr of a huge container
    if isinstance(value, str):     # as typed, its terminal-active characters escaped
        text = printable(value)
        return "'" + (text if len(text) <= limit else text[:limit - 3] + "...") + "'"
    text = repr(value)
    return printable(text if len(text) <= limit else text[:limit - 3] + "...")


def shorten_tokens(message: str) -> str:
    """`message` with every run of non-space characters longer than MAX_TOKEN cut to its start,
    '...' and its end: a 5 MB token in a damaged file must not become a 5 MB error line, and a
    long path keeps its file name."""
    head = (MAX_TOKEN - 3) // 2
    tail = MAX_TOKEN - 3 - head
    return re.sub(rf"\S{{{MAX_TOKEN + 1},}}", lambda m: m.group(0)[:head] + "..." + m.group(0)[-tail:], message)


class InputError(Exception):
    """Bad input from the user: a file, a config key or an option.

    ``str(err)`` is the single line the CLI prints: ``path:line: message``
    (the line number only where it applies).
    """

    def __init__(self, message: str, path: str | None = None, line: int | None = None):
        self.message = printable(shorten_tokens(message))
        self.path = path
        self.line = line
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = f"{self.path}:{self.line}: " if self.line is not None else f"{self.path}: "
        line = printable(where) + self.message
        cut = LIMITS.message_chars
        return line if len(line) <= cut else line[:cut - 3] + "..."


@dataclass(frozen=True)
class ClipOptions:
    """What the command reading a clip calls the options its messages suggest, so a hint names an
    option the user can type there: the clip's companion file (an AMC's ASF), its frame rate,
    and keeping a leading T-pose. The defaults are `lsopa ingest`'s (and `evaluate`'s)."""
    companion: str = "--asf"
    fps: str = "--fps"
    keep_tpose: str = "--keep-tpose or ingest.keep_tpose: true"

    @classmethod
    def of_clip(cls, which: str, keep_tpose_flag: bool = True) -> "ClipOptions":
        """Clip `which` ('a' or 'b') of a two-clip command (`blend`, `plot`: --asf-a, --fps-b);
        `keep_tpose_flag` False for a command without --keep-tpose (only the config key)."""
        keep = cls.keep_tpose if keep_tpose_flag else "ingest.keep_tpose: true in a --config file"
        return cls(f"--asf-{which}", f"--fps-{which}", keep)


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived (a scheduler, `timeout`, `docker stop`, a closed terminal).

    Raised from the signal handler like KeyboardInterrupt is for SIGINT, so every temporary
    folder and temporary file is removed on the way out; a BaseException, so no ``except
    Exception`` swallows it. The CLI exits with 128 + the signal number.
    """

    def __init__(self, signum: int, name: str):
        self.signum = signum
        self.name = name
        super().__init__(name)
