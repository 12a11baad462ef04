"""Error types shared by the whole package.

`InputError` is the one exception that means "the user gave us something bad"
(unknown name, malformed file, invalid number).  The CLI turns it into one line
on stderr and exit status 2; every other exception is an internal failure
(exit 1).  Raise it with a message that says what is wrong and where, e.g.
``InputError("part file x.json: polygon is self-intersecting at vertex 3")``.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input: reported as ``error: <message>`` with exit status 2."""


class SimulationError(RuntimeError):
    """A MuJoCo rollout diverged or otherwise could not be completed (exit 1)."""


class Terminated(BaseException):
    """SIGTERM arrived: unwinds like KeyboardInterrupt (cleanups run), exit status 143.

    Raised by the CLI's SIGTERM handler (:func:`feedsim.cli.main`).  It derives from
    BaseException so that ``except Exception`` blocks do not swallow it, while
    ``try/finally`` and ``except BaseException`` cleanups (temporary files) still run.
    """
