"""The exceptions the CLI turns into a clean one-line message: bad input, and a stop signal."""

import re


MAX_TOKEN = 80   # an error line quotes at most this much of any one token


def shorten_tokens(message: str) -> str:
    """`message` with every run of non-space characters longer than MAX_TOKEN cut to its start
    and '...': a 5 MB token in a damaged file must not become a 5 MB error line."""
    return re.sub(r"\S{%d,}" % (MAX_TOKEN + 1), lambda m: m.group(0)[:MAX_TOKEN - 3] + "...", message)


class InputError(Exception):
    """Bad input from the user: a file, a config key or an option.

    ``str(err)`` is the single line the CLI prints: ``path:line: message``
    (the line number only where it applies).
    """

    def __init__(self, message: str, path: str | None = None, line: int | None = None):
        self.message = shorten_tokens(message)
        self.path = path
        self.line = line
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = f"{self.path}:{self.line}: " if self.line is not None else f"{self.path}: "
        return where + self.message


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
