"""The paper's five cases reproduced offline: cases, closed loop, metrics, files, CLI."""

CASE_NUMBERS = (1, 2, 3, 4, 5)
CONTROLLERS = ("esc1", "esc2")
