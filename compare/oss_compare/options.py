"""What the command lines of oss-compare and oss-fit share: a parser whose
errors are one line (argparse prints its usage before them), and the
refusal of empty option values (an empty string never means "the
default"). bpy-free."""

import argparse
import sys


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors: 'PROG: error: MESSAGE', exit 2."""

    def error(self, message):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)


def empty_option(parser, args, expected):
    """The one-line error of the first option whose value is empty or blank
    (an empty string, or an empty item of a repeated option), or None.
    `expected`: {dest: what the option expects}; the option is named as the
    command line spells it."""
    names = {a.dest: (a.option_strings[0] if a.option_strings else a.dest.upper()) for a in parser._actions}
    for dest, what in expected.items():
        value = getattr(args, dest, None)
        values = value if isinstance(value, list) else [value]
        for v in values:
            if isinstance(v, str) and not v.strip():
                return f"{names.get(dest, dest)} '{v}': expected {what}"
    return None
