"""handsim's Python code: screwing_report, the screwing task's criteria from a run."""
