"""``python -m synth.calibration --report``: the calibration commands without the main CLI."""

import sys

from synth.cli.plant_calibration import main

sys.exit(main())
