"""The package's error and warning types, in one place so that a caller can catch them by kind.

Each is a ``ValueError`` (bad input is a ``ValueError`` throughout the
package, and the command line turns one into exit status 2), and
:class:`SlotError` is also a ``KeyError``, because ``Lot.slot`` raised a bare
``KeyError`` before and callers' ``except KeyError`` should keep working.
"""

from __future__ import annotations


class LotError(ValueError):
    """A lot file (or a lot) that cannot be used, with a message that says why."""


class SlotError(LotError, KeyError):
    """A slot number the lot does not have."""

    def __str__(self) -> str:  # KeyError's str() quotes its argument; the message should read as a sentence
        return str(self.args[0]) if self.args else ""


class SmoothingWarning(UserWarning):
    """The Eq. 6-7 smoother did not converge; the route carries the path it returned (see ``WorldPlan.smoothed``)."""
