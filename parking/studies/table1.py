"""Table 1 of the paper (Section 4): every (slot, way) pair parked from the entrance, beside the paper's row.

* :func:`table1` parks every pair. By default the lot fills up as in the
  paper's scenario 3: when the robot parks in slot k, slots 1 to k-1 hold cars.
* :func:`claims` checks each claim the paper makes about Table 1 against a
  table of ours and against the paper's own numbers.
* :func:`rank_correlations` compares each of our measures with the paper's
  column by Spearman's rank correlation.
"""

from __future__ import annotations

import math

import pandas as pd

from .. import paths
from ..config import MissionConfig
from ..mission import park, table1_pairs
from ..scene import Lot
from .records import RunRecord, to_frame

OCCUPANCIES = ("filling", "others", "empty")
#: The paper's order of rows: backward, forward, parallel.
WAY_ORDER = {"backward": 0, "forward": 1, "parallel": 2}


def load_paper_table1(path=paths.PAPER_TABLE1) -> pd.DataFrame:
    """The paper's Table 1 (our copy): slot, way, td_cm, tt_min, pgt_min."""
    table = pd.read_csv(path).rename(columns={"way_of_parking": "way"})
    expected = {"slot", "way", "td_cm", "tt_min", "pgt_min"}
    missing = expected - set(table.columns)
    if missing:
        raise ValueError(f"{path}: missing column(s) {sorted(missing)}")
    return table[["slot", "way", "td_cm", "tt_min", "pgt_min"]]


def occupied_for(lot: Lot, slot: int, occupancy: str) -> list[int]:
    """Which slots hold cars when the robot parks in ``slot``."""
    if occupancy == "filling":
        return [s.number for s in lot.slots if s.number < slot]
    if occupancy == "others":
        return [s.number for s in lot.slots if s.number != slot]
    if occupancy == "empty":
        return []
    raise ValueError(f"unknown occupancy {occupancy!r}; choose from {', '.join(OCCUPANCIES)}")


def park_record(lot: Lot, slot: int, way: str, occupied, config: MissionConfig = MissionConfig(), seed: int = 0,
                measure=None, **labels) -> RunRecord:
    """One parking as a record; a run that raises gives a record of its error instead of stopping a sweep.

    ``measure(run) -> dict`` adds columns of its own.
    """
    try:
        run = park(lot, slot, way, occupied=occupied, seed=seed, config=config)
    except Exception as exc:  # noqa: BLE001 - recorded, the sweep carries on
        return RunRecord.from_error(slot, way, exc, **labels)
    return RunRecord.from_run(run, measure, **labels)


def table1_records(lot: Lot, config: MissionConfig = MissionConfig(), occupancy: str = "filling", slots=None,
                   seed: int = 0) -> list[RunRecord]:
    """One record per (slot, way) pair of Table 1, in slot order."""
    pairs = [(n, w) for n, w in table1_pairs(lot) if not slots or n in slots]
    return [park_record(lot, n, w, occupied_for(lot, n, occupancy), config, seed) for n, w in pairs]


def beside_paper(ours: pd.DataFrame) -> pd.DataFrame:
    """Our rows with the paper's TD, TT and PGT beside them, in the paper's order of rows."""
    paper = load_paper_table1().rename(columns={"td_cm": "paper_td_cm", "tt_min": "paper_tt_min",
                                                "pgt_min": "paper_pgt_min"})
    table = ours.merge(paper, on=["slot", "way"], how="left")
    table["_order"] = table["way"].map(WAY_ORDER)
    return table.sort_values(["_order", "slot"], kind="stable").drop(columns="_order").reset_index(drop=True)


def table1(lot: Lot, config: MissionConfig = MissionConfig(), occupancy: str = "filling", slots=None,
           seed: int = 0, records: list | None = None) -> pd.DataFrame:
    """Our Table 1 beside the paper's: one row per (slot, way) pair, in the paper's order.

    Pass ``records`` (a list) to also receive the records, with their runs.
    """
    found = table1_records(lot, config, occupancy, slots, seed)
    if records is not None:
        records.extend(found)
    return beside_paper(to_frame(found))


def groups(lot: Lot) -> list[list[int]]:
    """Slots in groups that share a kind and a side of an aisle: 1-4, 5-7, 8-10, 11-14 on the paper lot."""
    keyed: dict[tuple, list[int]] = {}
    for s in lot.slots:
        keyed.setdefault((s.kind, s.opening, s.travel), []).append(s.number)
    return sorted((sorted(v) for v in keyed.values()), key=lambda g: g[0])


def _rising(values) -> bool:
    values = list(values)
    return all(b > a for a, b in zip(values, values[1:]))


def claims(table: pd.DataFrame, lot: Lot, td_column: str = "td_cm") -> pd.DataFrame:
    """Each claim the paper makes about Table 1, checked on ours and on the paper's numbers.

    ``table`` is :func:`table1`'s output (our columns and the paper's).
    """
    rows = []

    def add(claim, ours_holds, paper_holds, ours_detail, paper_detail):
        rows.append(dict(claim=claim, paper=bool(paper_holds), ours=bool(ours_holds), paper_detail=paper_detail,
                         ours_detail=ours_detail))

    perpendicular = sorted(table.loc[table.way == "forward", "slot"])

    def pair_rows(column):
        f = table[table.way == "forward"].set_index("slot")[column]
        b = table[table.way == "backward"].set_index("slot")[column]
        common = [n for n in perpendicular if n in b.index]
        return f.loc[common], b.loc[common]

    def where(mask_series):
        slots = [int(n) for n, ok in mask_series.items() if not ok]
        return "every slot" if not slots else "not at slot(s) " + ", ".join(map(str, slots))

    f, b = pair_rows("tt_min")
    pf, pb = pair_rows("paper_tt_min")
    add("forward parking takes less time than backward at every perpendicular slot",
        (f < b).all(), (pf < pb).all(), where(f < b), where(pf < pb))
    f, b = pair_rows(td_column)
    pf, pb = pair_rows("paper_td_cm")
    add("backward parking travels less than forward at every perpendicular slot",
        (b < f).all(), (pb < pf).all(), where(b < f), where(pb < pf))
    ours_ok, paper_ok, ours_bad, paper_bad = True, True, [], []
    for group in groups(lot):
        for way in sorted(set(table.way)):
            sub = table[(table.way == way) & table.slot.isin(group)].sort_values("slot")
            if len(sub) < 2:
                continue
            if not _rising(sub[td_column]):
                ours_ok = False
                ours_bad.append(f"{way} {group[0]}-{group[-1]}")
            if not _rising(sub["paper_td_cm"]):
                paper_ok = False
                paper_bad.append(f"{way} {group[0]}-{group[-1]}")
    add("TD rises with the slot number within each group", ours_ok, paper_ok,
        "every group" if ours_ok else "not in " + "; ".join(ours_bad),
        "every group" if paper_ok else "not in " + "; ".join(paper_bad))
    contacts = int(table["contacts"].fillna(0).sum()) if "contacts" in table else -1
    add("no collision in any parking", contacts == 0, True, f"{contacts} contacts in {len(table)} parkings",
        "stated (Abstract, Conclusion)")
    return pd.DataFrame(rows)


def rank_correlations(table: pd.DataFrame) -> pd.DataFrame:
    """Spearman rank correlation of each of our measures with the paper's column it compares with."""
    pairs = [("td_cm", "paper_td_cm"), ("td_manhattan_cm", "paper_td_cm"), ("f_d", "paper_td_cm"),
             ("tt_min", "paper_tt_min"), ("f_t", "paper_tt_min"), ("pgt_ms", "paper_pgt_min")]
    rows = []
    for ours, theirs in pairs:
        sub = table[[ours, theirs]].dropna()
        rho = sub[ours].rank().corr(sub[theirs].rank()) if len(sub) > 2 else math.nan
        rows.append(dict(ours=ours, paper=theirs, spearman_rho=float(rho), n=len(sub)))
    return pd.DataFrame(rows)
