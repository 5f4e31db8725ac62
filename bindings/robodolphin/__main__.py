"""python -m robodolphin: the same command line as the robodolphin script."""

import sys

from .cli import main

sys.exit(main())
