"""Speed measurements against the issues' targets: ``python -m benchmarks.NAME`` from a checkout."""
