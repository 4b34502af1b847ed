"""``python -m safeshed.cli``."""

import sys

from safeshed.cli import main

sys.exit(main())
