"""``python -m usvmission``."""

import sys

from usvmission.cli.main import main

sys.exit(main())
