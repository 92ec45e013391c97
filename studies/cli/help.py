"""Help pages of the command line: every option's default shown, examples kept as written."""

from __future__ import annotations

import argparse

__all__ = ["HelpFormatter", "examples"]


class HelpFormatter(argparse.HelpFormatter):
    """Descriptions wrapped, example epilogs as written; ``(default: X)`` after every option whose default means
    something.

    Like :class:`argparse.ArgumentDefaultsHelpFormatter`, but silent for
    defaults of None and False (an option that is off, or computed) and for
    help texts that already state their default.
    """

    def __init__(self, prog, indent_increment=2, max_help_position=32, width=None):
        super().__init__(prog, indent_increment=indent_increment, max_help_position=max_help_position,
                         width=width)

    def _fill_text(self, text, width, indent):
        if text.startswith("examples:"):
            return "".join(indent + line for line in text.splitlines(keepends=True))
        return super()._fill_text(text, width, indent)

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if ("default" in text or default is None or default is False or default is argparse.SUPPRESS
                or action.option_strings == [] or isinstance(action, argparse._HelpAction)):
            return text
        if isinstance(default, (list, tuple)):
            default = ",".join(str(v) for v in default)
        return f"{text} (default: {default})" if text else f"(default: {default})"


def examples(*lines: str) -> str:
    """An epilog listing example command lines."""
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)
