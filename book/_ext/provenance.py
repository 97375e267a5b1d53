"""Where a build of the book comes from: version, commit, date, contributors and licence.

A Sphinx extension and a module. As an extension it puts the provenance line
(:func:`footer_html`) into the footer of every HTML page, through the book
theme's own ``extra_footer`` option, and sets Sphinx's ``version`` and
``release``. ``tools/make_pdf.py`` imports :func:`provenance` for the PDF's
cover, so that the cover and the footers say the same thing.

The values come from the project's files, never typed into the book:

* version: ``[project] version`` of pyproject.toml;
* commit: the short hash of HEAD (``git rev-parse --short HEAD``), marked
  "with uncommitted changes" when the work tree differs from it;
* date: the date of that commit (not of the build, so that a rebuild of the
  same commit says the same);
* title, contributors and licences: CITATION.cff, whose ``license`` lists the
  code's first (MIT) and the text's second (CC-BY-4.0); the book's footer, the
  PDF's cover and the article (tools/make_article.py) print them in the same
  words, :func:`licence_statement`.

Set in ``config-inited`` (so in ``html_theme_options``, a value of the
configuration): Sphinx compares it with the last build's and rewrites every
page when the commit changed, so no page keeps an old footer.
"""

from __future__ import annotations

import html
import subprocess
import tomllib
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
#: How the SPDX identifiers of CITATION.cff are printed.
LICENCE_NAMES = {"MIT": "MIT", "CC-BY-4.0": "CC BY 4.0"}


def _git(*args: str, root: Path) -> str | None:
    try:
        done = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return done.stdout.strip()


def citation(root: Path = ROOT) -> dict:
    """CITATION.cff, parsed."""
    return yaml.safe_load((root / "CITATION.cff").read_text(encoding="utf-8"))


def contributors(cff: dict) -> list[str]:
    """The authors of CITATION.cff as printed: ``name`` (an entity), else given and family names."""
    names = []
    for author in cff.get("authors", []):
        name = author.get("name") or " ".join(p for p in (author.get("given-names"), author.get("family-names")) if p)
        if name:
            names.append(name.strip())
    return names


def provenance(root: Path = ROOT) -> dict:
    """Title, contributors, version, commit, date and licences of the checkout at ``root``."""
    cff = citation(root)
    version = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]
    commit = _git("rev-parse", "--short", "HEAD", root=root)
    date = _git("log", "-1", "--format=%cs", "HEAD", root=root) if commit else None
    # Only tracked files count: the book's build outputs are ignored, untracked work is not the text.
    dirty = bool(commit) and bool(_git("status", "--porcelain", "--untracked-files=no", root=root))
    if str(cff.get("version")) != version:
        raise ValueError(f"CITATION.cff says version {cff.get('version')}, pyproject.toml {version}")
    return {
        "title": cff["title"],
        "contributors": contributors(cff),
        "version": version,
        "commit": commit or "unknown (not a git checkout)",
        "dirty": dirty,
        "date": date or "unknown",
        "statement": licence_statement(cff),
    }


def licence_statement(cff: dict | None = None) -> str:
    """The one licence statement, from CITATION.cff's ``license`` list: [code's, text's]."""
    cff = citation() if cff is None else cff
    licences = cff.get("license")
    if not (isinstance(licences, list) and len(licences) == 2 and all(l in LICENCE_NAMES for l in licences)):
        raise ValueError(f"CITATION.cff's license should list the code's and the text's licences "
                         f"(two of {sorted(LICENCE_NAMES)}), not {licences!r}")
    code, text = (LICENCE_NAMES[l] for l in licences)
    return f"Code under the {code} licence; text and figures under {text}."


def commit_text(p: dict) -> str:
    return p["commit"] + (" with uncommitted changes" if p["dirty"] else "")


def footer_html(p: dict) -> str:
    """The provenance line of every HTML page's footer."""
    e = html.escape
    return (f'<p class="provenance">Version {e(p["version"])}, commit <code>{e(commit_text(p))}</code> '
            f'of {e(p["date"])}. {e(p["statement"])}</p>')


def _config_inited(app, config) -> None:
    p = provenance()
    config.version = config.release = p["version"]
    options = dict(config.html_theme_options or {})
    options["extra_footer"] = footer_html(p)
    config.html_theme_options = options


def setup(app):
    app.connect("config-inited", _config_inited)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
