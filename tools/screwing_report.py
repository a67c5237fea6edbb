#!/usr/bin/python3
"""The screwing task's criteria of a run, into its summary.json: handsim.screwing_report
(src/python/handsim/screwing_report.py) as a command.

    tools/screwing_report.py RUN_DIR [--cold COLD_RUN_DIR] [--repeat REPEAT_RUN_DIR]
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src", "python"))
from handsim import screwing_report  # noqa: E402

if __name__ == "__main__":
    screwing_report.main()
