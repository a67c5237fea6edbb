"""A Dask worker preload for test_sweep.py: handsim.run() lets the first
HANDSIM_TEST_FREE_RUNS runs of the cluster through, then waits while the file
HANDSIM_TEST_GATE exists, so that a test can kill a worker while it runs a point, however
fast or slow the machine is. Each waiting run leaves GATE.runs/waiting-PID."""

import os
import time

import handsim

# Dask may load a preload twice in one process: wrap the original run() once.
_run = getattr(handsim.run, "unwrapped", handsim.run)
GATE = os.environ["HANDSIM_TEST_GATE"]
FREE_RUNS = int(os.environ["HANDSIM_TEST_FREE_RUNS"])
WAIT_AT_MOST_S = 300  # a test that never opens the gate still ends


def _take_a_number(runs):
    """0 for the cluster's first run, 1 for its second, ...: mkdir is atomic across the
    workers' processes."""
    n = 0
    while True:
        try:
            os.mkdir(os.path.join(runs, str(n)))
            return n
        except FileExistsError:
            n += 1


def _gated_run(scenario, *args, **kwargs):
    runs = GATE + ".runs"
    if _take_a_number(runs) >= FREE_RUNS:
        open(os.path.join(runs, f"waiting-{os.getpid()}"), "w").close()
        deadline = time.monotonic() + WAIT_AT_MOST_S
        while os.path.exists(GATE) and time.monotonic() < deadline:
            time.sleep(0.02)
    return _run(scenario, *args, **kwargs)


_gated_run.unwrapped = _run
handsim.run = _gated_run
