"""The numbers the chapters quote, filled in when the book is built (parking.studies.findings).

Each notebook writes the facts its chapter's text quotes to book/generated/facts/NAME.json
(parking.io.write_facts); this extension makes each one a MyST substitution,
``{{ NAME_key }}``, and adds the first page's two findings tables, ``{{ findings_claims }}`` and
``{{ findings_headline }}``. A sentence with such a number cannot disagree with the results, and a
substitution with no fact behind it fails the build (MyST warns, and the book is built with -W).

Two more for the first page's summary: ``{{ verdict }}``, the overall verdict in the words of the
replication article's metadata (article/metadata.yaml, ``replication.type``, up to its colon), so that
book and article say the same; and ``{{ reproduce_runs }}``, ``{{ reproduce_job_min }}`` and
``{{ reproduce_longest_min }}``, from the timings table of the pipeline's last runs
(book/generated/tables/reproduce_runs.csv, as Snakemake measured them).
"""

import csv
from pathlib import Path

import yaml

from parking.studies import findings

BOOK = Path(__file__).resolve().parents[1]
ARTICLE_METADATA = BOOK.parent / "article" / "metadata.yaml"


def verdict(metadata: Path = ARTICLE_METADATA) -> str:
    """The article's overall verdict ("Partial replication, successful in part"), without its numbers."""
    kind = yaml.safe_load(metadata.read_text(encoding="utf-8"))["replication"]["type"]
    return kind.split(":", 1)[0].strip().rstrip(".")


def reproduce_times(table: Path) -> dict[str, str]:
    """The number of runs, their summed and their longest wall-clock time (minutes) in the timings table."""
    with table.open(encoding="utf-8", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    seconds = [float(row[-1].replace(",", "")) for row in body if row and row[-1].strip()]
    if not seconds or not ("second" in header[-1].lower() or "(s)" in header[-1]):
        raise ValueError(f"{table}: expected a last column of seconds, found {header[-1]!r}")
    return {"reproduce_runs": str(len(body)), "reproduce_job_min": f"{sum(seconds) / 60:.0f}",
            "reproduce_longest_min": f"{max(seconds) / 60:.0f}"}


def _add(app, config):
    subs = dict(getattr(config, "myst_substitutions", {}) or {})
    subs.update(findings.substitutions(BOOK / "generated" / "facts"))
    subs["verdict"] = verdict()
    timings = BOOK / "generated" / "tables" / "reproduce_runs.csv"
    if timings.is_file():
        subs.update(reproduce_times(timings))
    config.myst_substitutions = subs


def setup(app):
    app.connect("config-inited", _add)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
