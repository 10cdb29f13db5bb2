"""Benchmarks run by ``make bench``: one ``bench_*.py`` module per subject."""
