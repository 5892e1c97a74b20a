"""Where the tests find the repository's files, whichever folder below tests/ they live in."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
WTS_EXAMPLE = EXAMPLES / "wts_example.json"
GOLDEN = ROOT / "tests" / "golden"
