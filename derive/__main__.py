"""python -m derive --links N --out DIR: derive and emit one model."""

import sys

from .cli import main

sys.exit(main())
