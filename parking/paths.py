"""Every file-system location the project uses, in one place.

Generated artefacts (results, figures) live under ``data/results`` and
``book/generated``; both are ignored by git and rebuilt by ``make reproduce``.
"""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data"
SCENES = DATA / "scenes"
BENCHMARKS = DATA / "benchmarks"
RESULTS = DATA / "results"
BOOK = ROOT / "book"
FIGURES = BOOK / "generated" / "figures"
TABLES = BOOK / "generated" / "tables"
