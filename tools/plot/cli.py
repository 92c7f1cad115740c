"""The conventions every grantraj tool keeps, for the Python ones: messages
`grantraj TOOL: what: where`, exit 1 for bad data or a file, 2 for a bad command line."""
import argparse
import sys


class DataError(Exception):
    """Bad data or a file (exit 1): what, and where (a file, a dataset)."""

    def __init__(self, what, where=""):
        super().__init__(what)
        self.what, self.where = what, where


class Parser(argparse.ArgumentParser):
    """argparse with grantraj's message and exit code for a bad command line."""

    def __init__(self, tool, **kw):
        super().__init__(prog=f"grantraj {tool}", formatter_class=argparse.RawDescriptionHelpFormatter, **kw)
        self.tool = tool

    def error(self, message):
        print(f"grantraj {self.tool}: {message}\nRun 'grantraj help {self.tool}' for the options.", file=sys.stderr)
        sys.exit(2)


def run(tool, main):
    """Calls main(); a DataError becomes its one line and exit 1."""
    try:
        main()
    except DataError as e:
        where = f": {e.where}" if e.where else ""
        print(f"grantraj {tool}: {e.what}{where}", file=sys.stderr)
        sys.exit(1)
    except BrokenPipeError:
        sys.exit(1)
