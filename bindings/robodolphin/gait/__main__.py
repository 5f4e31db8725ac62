"""``python -m robodolphin.gait``: deprecated; use ``robodolphin gait``."""

import sys
import warnings

from ..cli import main

warnings.warn("python -m robodolphin.gait is deprecated; use `robodolphin gait`", DeprecationWarning, stacklevel=1)
sys.exit(main(["gait", *sys.argv[1:]]))
