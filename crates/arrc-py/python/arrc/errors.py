"""The exceptions arrc raises, one hierarchy under :class:`ArrcError` (a ``ValueError``).

* :class:`ParameterError`: a controller parameter is refused (``ARC(k=-1)``,
  ``simulate(..., gamma=[1, 2])``); the message names ``controller.<name>.<field>``.
* :class:`ScenarioError`: a scenario, preset name, override of a scenario field or sweep spec
  is refused; the message names the field's path (``plant.mass``, ``grid.k[2]``).
* :class:`LogError`: an MCAP log cannot be written or read as asked (a refused target); also an
  ``OSError``.
* :class:`CorruptLogError`: a log is corrupt, truncated, over a reader limit, or has a topic
  the reader does not decode.

Operating-system failures stay the built-in ``OSError`` subclasses (``FileNotFoundError``,
``PermissionError``), memory exhaustion ``MemoryError`` and Ctrl-C ``KeyboardInterrupt``.
Every other bad argument is a ``TypeError`` or ``ValueError`` naming the argument.
"""


class ArrcError(ValueError):
    """Base of arrc's own exceptions: a value arrc refuses (a ``ValueError``)."""


class ParameterError(ArrcError):
    """A controller parameter is refused; the message names ``controller.<name>.<field>``."""


class ScenarioError(ArrcError):
    """A scenario, a scenario field or a sweep spec is refused; the message names its path."""


class LogError(ArrcError, OSError):
    """An MCAP log cannot be written or read as asked (also an ``OSError``)."""


class CorruptLogError(LogError):
    """An MCAP log is corrupt, truncated, over a reader limit or not decodable."""


__all__ = ["ArrcError", "ParameterError", "ScenarioError", "LogError", "CorruptLogError"]
