"""The plant tests import their shared helpers (plant_fmus.py) by name: pytest runs with
--import-mode=importlib, which puts no test folder on sys.path."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
