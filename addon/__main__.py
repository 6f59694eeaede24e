"""python3 -m ecmaps (see cli.py)."""
import sys

from .cli import main

sys.exit(main())
