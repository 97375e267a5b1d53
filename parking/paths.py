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
PAPER_TABLE1 = DATA / "paper" / "table1.csv"
EXPERIMENTS = ROOT / "experiments"
RUNS_FILE = EXPERIMENTS / "runs.yaml"
BUILD = ROOT / "build"                 # the workflow's own outputs (build/runs, build/executed, ...)
MOVINGAI = BENCHMARKS / "movingai"
TPCAP = BENCHMARKS / "tpcap"
WARTHOG = BENCHMARKS / "warthog.csv"        # warthog's quoted grid-search times (its source: data/benchmarks/README.md)


def outputs(root: str | Path = "") -> tuple[Path, Path, Path]:
    """(results, figures, tables) directories: the project's own, or the same layout under ``root``.

    Notebooks take ``root`` as a parameter, so a test can run them into a scratch directory.
    """
    if not str(root):
        return RESULTS, FIGURES, TABLES
    base = Path(root)
    return base / "data" / "results", base / "book" / "generated" / "figures", base / "book" / "generated" / "tables"
