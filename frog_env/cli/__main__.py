"""`python -m frog_env.cli`: the `frogswim` command."""

import sys

from . import main

sys.exit(main())
