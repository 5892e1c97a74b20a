"""Where the tests find the repository's files, whichever folder below tests/ they live in."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
WTS_EXAMPLE = EXAMPLES / "wts_example.json"
GOLDEN = ROOT / "tests" / "golden"


def tchecker_bin() -> Path | None:
    """The directory holding TChecker's tck-syntax and tck-liveness ($MITLKIT_TCHECKER_BIN, else a
    `shared/bin` beside the checkout or above it), or None."""
    import os

    env = os.environ.get("MITLKIT_TCHECKER_BIN")
    candidates = [Path(env)] if env else [d / "shared" / "bin" for d in ROOT.parents]
    return next((d for d in candidates if (d / "tck-liveness").is_file() and (d / "tck-syntax").is_file()), None)
