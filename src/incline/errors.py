"""The one exception class of expected errors (bad input, unreadable or wrong-kind files).

``incline`` reports an :class:`InputError` (and any ``ValueError``) as one line
``incline COMMAND: error: ...`` and exits with status 2; anything else is a bug and keeps
its traceback (``incline --debug`` shows the traceback of expected errors too).
"""
from __future__ import annotations


class InputError(ValueError):
    """Bad user input: reported as one clear line, exit status 2."""
