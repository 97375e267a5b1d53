"""The command line: ``python -m parking.studies.robustness --trials 1000 --out DIR`` runs (or resumes) one set of trials."""

from __future__ import annotations


import argparse
import sys


from parking.lot.model import load_lot
from parking.studies.robustness.cache import collect, run_trials
from parking.studies.robustness.trials import make_trials



# ----------- cli

def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m parking.studies.robustness",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", required=True, help="directory for the per-trial result files")
    parser.add_argument("--noise-scale", type=float, default=1.0)
    parser.add_argument("--lying-rate", type=float, default=0.0)
    args = parser.parse_args(argv)
    lot = load_lot("paper")
    try:
        specs = make_trials(lot, args.trials, args.seed, args.noise_scale, lying_rate=args.lying_rate)
    except ValueError as exc:
        parser.error(str(exc))
    ran = run_trials(specs, args.out)
    table = collect(args.out, specs)
    print(f"{len(table)} trials in {args.out} ({ran} run now); success {table.success.mean():.1%}, "
          f"contacts {int(table.contacts.sum())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
