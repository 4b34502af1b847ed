"""``python -m safeshed.cli``."""

import sys

from safeshed.cli.main import main

sys.exit(main())
