"""An author-year label style for the book's bibliography.

sphinxcontrib-bibtex's default formatting style ("alpha") labels each entry
with letters made of the authors' initials, which turns Çelebi, Khan, Demirhan
and Gol Mohammadzadeh into "[cCelebiKDGM21]". The citations in the text are
already author-year (``bibtex_reference_style = author_year``); this style
gives the bibliography the same labels: "Çelebi et al. 2021".
"""

from pybtex.plugin import register_plugin
from pybtex.style.formatting.unsrt import Style as UnsrtStyle
from pybtex.style.labels import BaseLabelStyle


def _name(person) -> str:
    """The last names as a reader sees them ("Çelebi", not "{\\c{C}}elebi")."""
    return " ".join(str(n) for n in person.rich_last_names)


class AuthorYearLabels(BaseLabelStyle):
    def format_labels(self, sorted_entries):
        labels = list(self._labels(sorted_entries))
        # Two entries with the same authors and year: "2021a", "2021b", in the bibliography's order.
        seen = {}
        for label in labels:
            if labels.count(label) > 1:
                seen[label] = seen.get(label, -1) + 1
                yield label + "abcdefghijklmnopqrstuvwxyz"[seen[label]]
            else:
                yield label

    def _labels(self, sorted_entries):
        for entry in sorted_entries:
            people = entry.persons.get("author") or entry.persons.get("editor") or []
            names = [_name(p) for p in people]
            if not names:
                who = entry.fields.get("title", entry.key)
            elif len(names) == 1:
                who = names[0]
            elif len(names) == 2:
                who = f"{names[0]} and {names[1]}"
            else:
                who = f"{names[0]} et al."
            year = entry.fields.get("year", "n.d.")
            yield f"{who} {year}"


class AuthorYearStyle(UnsrtStyle):
    default_label_style = "authoryear"
    default_sorting_style = "author_year_title"


def setup(app):
    register_plugin("pybtex.style.labels", "authoryear", AuthorYearLabels)
    register_plugin("pybtex.style.formatting", "authoryear", AuthorYearStyle)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
