"""Speed measurements against the issues' targets, run from a checkout: ``python -m benchmarks.NAME``."""
