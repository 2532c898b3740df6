"""How the command-line tools talk: help that shows every default, and consoles that wrap
lines only on a terminal.

Output that goes to a file or a pipe is read by programs (``grep``, a CI log, the bench
reading a child soft-PLC's last error line), so a message there stays on one line however
long, and a table keeps its natural width instead of being folded to 80 columns.
"""

from __future__ import annotations

import argparse

from rich.console import Console

FILE_WIDTH = 1000
"""Width (characters) a console assumes when its output is not a terminal: enough for a
table of long tag names and paths, and no line is wrapped anyway."""


def console(*, stderr: bool = False) -> Console:
    """A rich console on stdout (or stderr) that wraps only when that is a terminal."""
    out = Console(stderr=stderr, emoji=False)
    if not out.is_terminal:
        out.soft_wrap = True
        out.width = FILE_WIDTH
    return out


class DefaultsHelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Help that ends every option's text with its default, as ``(default: X)``.

    An option whose help already says its default (or whose default is computed later and
    so is ``None``: the help must then say what it is) is left as written; a flag shows
    ``(default: off)``, a required option ``(required)``.
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if action.required and action.option_strings:
            return f"{text} (required)"
        if not action.option_strings or "default" in text or action.default is None:
            return text
        if action.default is argparse.SUPPRESS:
            return text
        if isinstance(action.default, bool):
            return f"{text} (default: {'on' if action.default else 'off'})"
        return f"{text} (default: %(default)s)"


def show_defaults(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Give ``parser`` and every sub-command under it, however deep, the
    :class:`DefaultsHelpFormatter`; returns ``parser``."""
    parser.formatter_class = DefaultsHelpFormatter
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                show_defaults(sub)
    return parser
