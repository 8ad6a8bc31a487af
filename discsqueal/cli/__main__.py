"""``python -m discsqueal.cli``: the same as the ``discsqueal`` command."""

import sys

from . import main

sys.exit(main())
