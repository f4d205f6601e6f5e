"""Make the test-only reference implementation (tests/reference.py) importable from subfolders."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
