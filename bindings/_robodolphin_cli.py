"""The ``robodolphin`` console script's entry point, outside the package on purpose.

Importing ``robodolphin.cli`` takes a fifth of a second or more (NumPy, the C++
core; `robodolphin --version` is answered before it).  Python runs a package's ``__init__`` before any of
its modules, so a Ctrl-C handler installed inside the package would come too
late: this module imports nothing heavy, installs the handler first, then
imports the command line.  A Ctrl-C during the imports is one line and exit
code 130 (nothing has been done yet); once they are done, Python's own
handler is back and the command line handles Ctrl-C itself.
"""

import os
import signal
import sys


def _interrupted_while_starting(signum, frame):
    os.write(2, b"\nrobodolphin: interrupted while starting; nothing was done\n")
    os._exit(130)  # no cleanup to do: nothing has started, and an import half done must not go on


def main() -> int:
    signal.signal(signal.SIGINT, _interrupted_while_starting)
    if [a for a in sys.argv[1:] if a != "--debug"] == ["--version"]:
        # What the parser's --version prints, without importing the command line (NumPy, the core).
        from robodolphin._version import __version__

        print(f"robodolphin {__version__}")
        return 0
    from robodolphin.cli import main as run

    signal.signal(signal.SIGINT, signal.default_int_handler)
    return run()


if __name__ == "__main__":
    sys.exit(main())
