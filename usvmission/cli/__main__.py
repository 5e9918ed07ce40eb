"""``python -m usvmission.cli``."""

import sys

from usvmission.cli.main import main

sys.exit(main())
