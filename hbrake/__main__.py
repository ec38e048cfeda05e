"""``python -m hbrake``."""

import sys

from hbrake.cli import main

sys.exit(main())
