"""A Dask worker preload for test_sweep.py: handsim.run() dies of SIGSEGV on a scenario
whose box weighs 0.12 kg, as a crash in the simulator would kill the worker's process."""

import os
import signal

import handsim

# Dask may load a preload twice in one process: wrap the original run() once.
_run = getattr(handsim.run, "unwrapped", handsim.run)


def _crashing_run(scenario, *args, **kwargs):
    if "\n  mass: 0.12\n" in scenario.resolved_yaml():
        os.kill(os.getpid(), signal.SIGSEGV)
    return _run(scenario, *args, **kwargs)


_crashing_run.unwrapped = _run
handsim.run = _crashing_run
