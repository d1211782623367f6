"""``python -m iapf``."""

import sys

from iapf.cli import main

sys.exit(main())
