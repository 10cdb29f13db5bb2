"""``python -m benchmarks``: run every ``benchmarks/bench_*.py`` in name order.

Each module has ``main() -> list[str]`` returning the lines it reports; this runner
prints the machine first, then each module's lines, so one run gives comparable ratios.
"""

from __future__ import annotations

import importlib
import os
import platform
import sys
import time
from pathlib import Path


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def main(argv: list[str]) -> int:
    only = set(argv)
    print(f"machine: {machine()}")
    here = Path(__file__).parent
    for path in sorted(here.glob("bench_*.py")):
        name = path.stem
        if only and name not in only and name.removeprefix("bench_") not in only:
            continue
        start = time.perf_counter()
        module = importlib.import_module(f"benchmarks.{name}")
        print(f"\n## {name}")
        for line in module.main():
            print(f"  {line}", flush=True)
        print(f"  ({time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
