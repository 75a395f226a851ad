"""``python -m lfckit.cli``: the command line."""

import sys

from lfckit.cli.main import main

sys.exit(main())
