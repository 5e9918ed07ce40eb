"""
The command line (argparse lives only here).

One module per group of commands (``chart``, ``plan``, ``vehicle``, ``demo``), shared helpers in
``common``, the parser and the entry point in ``main``. Printing and exit codes live only in this
package. May import anything in ``usvmission``; nothing else imports it.
"""

from usvmission.cli.main import main

__all__ = ["main"]
