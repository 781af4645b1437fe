"""tests/server: make the shared reference helpers in ``serversupport.py`` importable."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
