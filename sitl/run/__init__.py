"""Headless SITL runs: scenarios, the two-process orchestration, tlog decoding, report and figures."""
