"""``python -m parking.studies.robustness``: see :mod:`parking.studies.robustness.cli`."""

import sys

from parking.studies.robustness.cli import main

sys.exit(main())
