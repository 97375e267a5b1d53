"""One name per quantity (issue 21): parking.quantities against the records, the results, the book and the code."""

import csv
import dataclasses
import math
import re
from pathlib import Path

import pytest

import parking
from parking import quantities
from parking.mission.metrics import TRAJECTORY_COLUMNS, Metrics
from parking.paths import BOOK, RESULTS, ROOT
from parking.studies import display
from parking.studies.records import RunRecord

#: The retired names that are no English word or attribute elsewhere: none may appear as a token in the code,
#: the notebooks, the book, the article or the README, except where a line below says why.
RETIRED_TOKENS = ("td_cm", "td_manhattan_cm", "f_d", "f_t", "f_d_path", "path_length_cm", "planning_ms")
ALLOWED = {
    "parking/quantities.py": "the list of retired names itself",
    "parking/studies/simspeed.py": "the Metrics field names of the older commits it times",
    "parking/studies/table1.py": "the paper's own column label in data/paper/table1.csv (PAPER_COLUMNS)",
    "parking/studies/display.py": "the paper file's column whose precision its values keep (PAPER_COLUMNS)",
    "book/glossary.md": "says which name was retired and why",
    "tests/test_quantities.py": "this test",
    "tests/test_studies_table1.py": "a malformed copy of the paper's file",
    "tests/test_studies_display.py": "the paper file's columns, and a comment on the old name",
}


def test_every_quantity_carries_its_unit_and_a_definition():
    for q in quantities.QUANTITIES:
        if q.unit:
            # names in lower case, "/" as "_": energy_j for J, peak_speed_m_s for m/s
            assert q.key.endswith("_" + q.unit.lower().replace("/", "_")), q.key
            assert f"({q.unit})" in q.header, q.header
        assert q.definition.endswith(".") and len(q.definition) > 30, q.key
    assert len(quantities.QUANTITY) == len(quantities.QUANTITIES)
    assert not set(quantities.QUANTITY) & set(quantities.LABELS)
    assert not (set(quantities.QUANTITY) | set(quantities.LABELS)) & set(quantities.RETIRED)
    with pytest.raises(ValueError, match="'td_cm' is a retired name: use driven_cm .* or f_d_path_m"):
        quantities.quantity("td_cm")
    with pytest.raises(ValueError, match="unknown quantity 'furlongs'"):
        quantities.quantity("furlongs")


def test_metrics_and_records_take_their_names_from_the_glossary():
    assert [f.name for f in dataclasses.fields(Metrics)] == \
        [k for k in (q.key for q in quantities.QUANTITIES) if k in {f.name for f in dataclasses.fields(Metrics)}]
    for field in dataclasses.fields(Metrics):
        quantities.quantity(field.name)
    m = Metrics(*[0.0] * 12)
    row = RunRecord(1, "forward", metrics=m).to_row()
    for column in row:
        quantities.check_column(column)
    for column in TRAJECTORY_COLUMNS:
        quantities.check_column(column)


def test_the_books_headers_are_the_glossarys():
    for q in quantities.QUANTITIES:
        assert display.HEADERS[q.key] == q.header
    headers = list(display.HEADERS.values())
    assert len(set(h for h in headers if h in {q.header for q in quantities.QUANTITIES})) == len(quantities.QUANTITIES)


def test_the_glossary_page_holds_the_table_of_quantities(tmp_path):
    page = (BOOK / "glossary.md").read_text(encoding="utf-8")
    block = page.split(quantities.GLOSSARY_BEGIN, 1)[1].split(quantities.GLOSSARY_END, 1)[0]
    assert block.strip() == quantities.glossary_table().strip(), "run python -m parking.quantities"
    for q in quantities.QUANTITIES:
        assert f"| `{q.key}` |" in block and q.header in block
    copy = tmp_path / "glossary.md"
    copy.write_text(page.replace(block, "\n| stale |\n"), encoding="utf-8")
    assert quantities.write_glossary(copy) and copy.read_text(encoding="utf-8") == page
    assert not quantities.write_glossary(copy)


def _tokens(path: Path):
    pattern = re.compile(r"(?<![\w.])(" + "|".join(RETIRED_TOKENS) + r")(?!\w)")
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        for m in pattern.finditer(line):
            yield n, m.group(1), line.strip()


def test_no_retired_name_in_the_code_notebooks_book_article_or_readme():
    files = [ROOT / "README.md", *sorted((ROOT / "article").glob("*.md")), *sorted(BOOK.glob("*.md"))]
    for folder, suffixes in (("parking", (".py",)), ("experiments", (".ipynb",)), ("tools", (".py",)),
                             ("tests", (".py",))):
        files += [p for p in sorted((ROOT / folder).rglob("*")) if p.suffix in suffixes]
    found = [(str(p.relative_to(ROOT)), n, name, line) for p in files for n, name, line in _tokens(p)
             if str(p.relative_to(ROOT)) not in ALLOWED]
    assert not found, found


def _header(path) -> list[str]:
    with open(path, newline="", encoding="utf-8") as f:
        return next(csv.reader(f), [])


def _results_tables():
    return sorted(RESULTS.rglob("*.csv")) if RESULTS.is_dir() else []


@pytest.mark.skipif(not _results_tables(), reason="needs data/results from `make reproduce`")
def test_every_results_column_is_a_quantity_or_a_label():
    problems = []
    for path in _results_tables():
        for column in _header(path):
            try:
                quantities.check_column(column)
            except ValueError as exc:
                problems.append(f"{path.relative_to(ROOT)}: {exc}")
    assert not problems, "\n".join(problems)


def _book_tables():
    folder = BOOK / "generated" / "tables"
    return sorted(folder.glob("*.csv")) if folder.is_dir() else []


@pytest.mark.skipif(not _book_tables(), reason="needs book/generated from `make book`")
def test_no_book_table_header_uses_a_retired_name_or_phrase():
    problems = []
    for path in _book_tables():
        for h in _header(path):
            if h in quantities.RETIRED or h == "TD (cm)" or any(p in h for p in quantities.RETIRED_HEADER_WORDS):
                problems.append(f"{path.name}: {h!r}")
            # A measured quantity is headed as the glossary heads it, wherever it is.
            if h in quantities.QUANTITY and h != quantities.QUANTITY[h].header:
                problems.append(f"{path.name}: {h!r} was not given its header")
    assert not problems, "\n".join(problems)


def test_a_quantity_in_a_json_output_has_its_unit_in_its_key():
    # A run's summary is what `park --json` prints: every key a quantity or a label, none retired.
    lot = parking.load_lot()
    run = parking.park(lot, 5, "parallel")
    for key, value in run.summary().items():
        if key == "real_time_factor":
            continue
        quantities.check_column(key)
        if key in quantities.QUANTITY and quantities.QUANTITY[key].unit:
            assert isinstance(value, float) and math.isfinite(value), key
