"""The numbers the chapters quote, filled in when the book is built (parking.studies.findings).

Each notebook writes the facts its chapter's text quotes to book/generated/facts/NAME.json
(parking.io.write_facts); this extension makes each one a MyST substitution,
``{{ NAME_key }}``, and adds the first page's two findings tables, ``{{ findings_claims }}`` and
``{{ findings_headline }}``. A sentence with such a number cannot disagree with the results, and a
substitution with no fact behind it fails the build (MyST warns, and the book is built with -W).
"""

from pathlib import Path

from parking.studies import findings

BOOK = Path(__file__).resolve().parents[1]


def _add(app, config):
    subs = dict(getattr(config, "myst_substitutions", {}) or {})
    subs.update(findings.substitutions(BOOK / "generated" / "facts"))
    config.myst_substitutions = subs


def setup(app):
    app.connect("config-inited", _add)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
