"""Exception types shared across the package.

Every error a user can provoke with bad input derives from :class:`SynthError`, so the
command line can print a one-line message instead of a traceback.
"""


class SynthError(Exception):
    """Base class of every error caused by bad input or an impossible request."""


class NetworkParseError(SynthError, ValueError):
    """A network string or graph description is malformed.

    ``position`` is the 0-based index of the offending character (or ``None``).
    """

    def __init__(self, message: str, text: str = "", position: int | None = None):
        self.text = text
        self.position = position
        if position is not None:
            message = f"{message} at position {position}: {_excerpt(text, position)}"
        super().__init__(message)


def _excerpt(text: str, position: int, width: int = 30) -> str:
    """One line of ``text`` around ``position`` with ``^`` just before the character there
    (at the end for an end of input), at most ``width`` characters each side."""
    text = str(text)
    before = _printable(text[max(0, position - width):position])
    after = _printable(text[position + 1:position + 1 + width])
    return (("…" if position > width else "") + before + "^"
            + _printable(text[position:position + 1])
            + after + ("…" if position + 1 + width < len(text) else ""))


def _printable(text: str) -> str:
    """``text`` with line breaks and other unprintable characters escaped (one line)."""
    return "".join(ch if ch.isprintable() else ch.encode("unicode_escape").decode("ascii")
                   for ch in text)


class NotPositiveRealError(SynthError, ValueError):
    """A function handed to a realiser (or PR-only routine) is not positive-real."""


class InfeasibleError(SynthError, RuntimeError):
    """An optimisation or solve has no feasible point or failed to converge."""


class TrimError(SynthError, RuntimeError):
    """A steady-turning trim does not exist or its solve did not converge."""


class ParameterError(SynthError, ValueError):
    """A parameter set or parameter vector is invalid (the offending field is named)."""


class EnvironmentProblem(SynthError, OSError):
    """The environment, not the input, stops the command: an output path that cannot be
    written, a store in use by another process, a file that cannot be read.  The command
    line exits 1 for these (2 for every other :class:`SynthError`)."""

    exit_code = 1


def exit_code_of(exc: BaseException) -> int:
    """The command line's exit status for ``exc``: 2 for bad input, 1 for the environment."""
    return int(getattr(exc, "exit_code", 2)) if isinstance(exc, SynthError) else 1
