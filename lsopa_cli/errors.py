"""The one exception type the CLI turns into a clean one-line message."""


class InputError(Exception):
    """Bad input from the user: a file, a config key or an option.

    ``str(err)`` is the single line the CLI prints: ``path:line: message``
    (the line number only where it applies).
    """

    def __init__(self, message: str, path: str | None = None, line: int | None = None):
        self.message = message
        self.path = path
        self.line = line
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = f"{self.path}:{self.line}: " if self.line is not None else f"{self.path}: "
        return where + self.message
