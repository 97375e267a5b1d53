"""The numbers the robustness chapter's text quotes."""

from __future__ import annotations



import pandas as pd

from parking.config import MissionConfig
from parking.lot.model import Lot
from parking.studies.robustness.sets import SINGLE_SOURCES, scale_name
from parking.studies.robustness.tables import chosen_slot, lying_row, per_slot, reasons, sent_to, summarise, touched



# ----------- facts
# The numbers the chapter's text quotes.

def _num(x, digits: int = 2) -> str:
    """A number as the chapter prints it: at most ``digits`` decimals, no trailing zeros."""
    text = f"{float(x):.{digits}f}"
    return text.rstrip("0").rstrip(".") if "." in text else text


def _plural(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


def contacts_sentence(touched_trials: pd.DataFrame, where: str = "in any set or at any noise scale") -> str:
    """What the chapter says of the trials that touched a wall or a car (:func:`touched`), from the trials."""
    if touched_trials.empty:
        return " ".join(filter(None, ("no trial", where, "touched a wall or a car")))
    t = touched_trials
    scales = ", ".join(scale_name(v) for v in sorted(set(t.noise_scale)))
    sets = ", ".join(sorted(set(t.variant.fillna("default").replace("", "default"))))
    return (f"{_plural(len(t), 'trial')} touched a wall or a car ({_plural(int(t.contacts.sum()), 'contact')}; "
            f"set {sets}; noise scale {scales})")


def facts(tables: dict, lot: Lot, noise_scales, slot_noise_scale, config: MissionConfig = MissionConfig(),
          single_source_trials: int | None = None) -> dict:
    """The numbers and generated sentences of the Robustness chapter, from the trials themselves.

    ``tables`` is :func:`~parking.studies.robustness.sets.run_sets`'s. Every value is a string, as the chapter prints it; the book puts
    them into its text as ``{{ robustness_<key> }}`` (``parking.io.write_facts``).
    """
    largest, loud = max(noise_scales), scale_name(slot_noise_scale)
    numbers = [s.number for s in lot.slots]
    default = tables["default"]
    d = summarise(default, "default")
    noise_sets = {s: tables[f"noise_{scale_name(s)}"] for s in noise_scales}
    every = [default, *noise_sets.values(), *(tables[f"{v}_{scale_name(largest)}"] for v in SINGLE_SOURCES),
             tables["lying"], tables["lying_first"], tables[f"slots_{loud}"]]
    hit = touched(every)
    out = {
        "default_trials": f"{len(default):,}", "default_with_free": f"{d['trials'] - d['lot full']:,}",
        "default_parked": f"{d['parked']:,}", "default_rate": _num(d["success rate (%)"], 1),
        "default_interval": d["95 % interval (%)"].replace("–", " to "),
        "default_contacts_sentence": contacts_sentence(touched([default]), ""),  # "In the default set ..."
        "default_max_position_cm": _num(d["max position error (cm)"]),
        "default_max_heading_deg": _num(d["max heading error (deg)"]),
        "tolerance_position_cm": _num(100 * config.max_position_error_m),
        "tolerance_heading_deg": _num(config.max_heading_error_deg),
        "contacts_all": str(int(hit.contacts.sum())), "touched_trials": str(len(hit)),
        "contacts_sentence": contacts_sentence(hit),
        "trials_all": f"{sum(len(t) for t in every):,}",
        "largest_scale": scale_name(largest),
    }
    failing = [(s, reasons(df)) for s, df in noise_sets.items() if reasons(df)["failed"] > 0]
    if failing:
        scale, row = failing[0]
        out.update(first_failing_scale=scale_name(scale), first_failing_failed=str(row["failed"]),
                   first_failing_position_only=str(row["only the position tolerance"]))
    clean = noise_sets[min(noise_scales)]
    n = single_source_trials or min(len(tables[f"{v}_{scale_name(largest)}"]) for v in SINGLE_SOURCES)
    out["clean_position_cm"] = _num(summarise(clean.head(n), "")["median position error (cm)"])
    out["clean_tt_min"] = _num(summarise(clean.head(n), "")["median TT (min)"])
    for v in SINGLE_SOURCES:
        one = summarise(tables[f"{v}_{scale_name(largest)}"], v)
        key = v.split("_")[0]
        out[f"{key}_only_position_cm"] = _num(one["median position error (cm)"])
        out[f"{key}_only_tt_min"] = _num(one["median TT (min)"])
    chosen = chosen_slot(default).value_counts()
    out["slot1_pct"] = _num(100 * chosen.get(numbers[0], 0) / len(default), 0)
    out["slot2_pct"] = _num(100 * chosen.get(numbers[1], 0) / len(default), 0)
    slot_set = tables[f"slots_{loud}"]
    hard = per_slot(slot_set, sent_to(slot_set, numbers))
    by_kind = (100 * hard.success).groupby([lot.slot(int(n)).kind for n in hard.index]).mean()
    for kind, rate in by_kind.items():
        out[f"{kind}_success_pct"] = _num(rate, 0)
    for name, key in (("lying", "lying"), ("lying_first", "lying_first")):
        row = lying_row(tables[name], name)
        out[f"{key}_sent"] = str(row["trials sent into a car"])
        out[f"{key}_found"] = str(row["cars found by the sonar"])
        out[f"{key}_trials"] = str(row["trials"])
    return out
