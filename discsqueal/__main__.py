"""``python -m discsqueal``: the same as the ``discsqueal`` command."""

import sys

from .cli import main

sys.exit(main())
