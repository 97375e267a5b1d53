"""Which lines of a MyST page are inside a literal block: the one reading the book's tools share.

A fence that opens no directive and carries an info string (```` ```console ````,
```` ````md ````) opens a literal block: an example of a chapter's source or a console
session, whose text is shown, not parsed. It ends at the next fence of the same
characters that opens no directive. A bare fence (```` ``` ````) is taken to close a
directive, since the directives' own nesting is not followed. Used by
``tools/prepare_book.py`` (the generated files a page refers to) and
``book/_ext/downloads.py`` (the notebooks and tables a chapter names).
"""

from __future__ import annotations

import re
from collections.abc import Iterator

FENCE = re.compile(r"\s*(`{3,}|:{3,})(\{[\w-]+\})?")


def literal_flags(text: str, keepends: bool = False) -> Iterator[tuple[str, bool]]:
    """Each line of ``text`` with whether it belongs to a literal block (its fences included)."""
    literal = None
    for line in text.splitlines(keepends=keepends):
        fence = FENCE.match(line)
        if literal:
            if fence and fence.group(1) == literal and not fence.group(2):
                literal = None
            yield line, True
        elif fence and not fence.group(2) and line.strip() != fence.group(1):
            literal = fence.group(1)
            yield line, True
        else:
            yield line, False
