"""python3 -m sunlit.farm COMMAND ... (sunlit.farm.cli)."""

import sys

from .cli import main

sys.exit(main())
