"""The planner beside the 50 Hz loop: solves run where they cannot block it, and land on the vehicle's clock.

``PlanWorker.request(t, ...)`` asks for a family of loops (``companion.cycle_plan``) for a
profile and a drag factor at vehicle time ``t``; the answer is *due* at ``t + latency_s`` and
``poll(t)`` hands it over then, never earlier, so a plan takes effect at a vehicle time that
does not depend on how fast the machine is. With ``wait`` (lockstep and offline flights) a
poll at or after the due time waits for the answer if it is not in yet: runs repeat exactly.
Without it (real time) a poll never waits: an answer that arrives after its due time is
handed over when it arrives and counted late, and the 50 Hz loop flies the previous plan
meanwhile (or, before the first, the caller's hold). One request is in flight at a time.

``mode: process`` solves in a child process (CasADi's graph building holds the GIL for up to
a second, so a thread would stall the loop), which builds its solvers before the flight (the
constructor waits for it); ``mode: inline`` solves in the caller at the request (offline
campaigns, tests), building a solver on its first use and keeping it for the process's later
flights. Both give the same families: IPOPT is deterministic.
"""

from __future__ import annotations

import multiprocessing as mp
import statistics
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

from companion.airframe import Airframe
from companion.cycle_plan import CycleFamily, CyclePlanner, PlanParams

class _Solver:
    """Planners by profile form (``companion.cycle_plan.FORMS``), built on first use (seconds each) and kept.

    The planners of a process outlive a flight: an offline campaign's worker flies many flights
    of one airframe and builds each form once (``_SOLVERS``)."""

    def __init__(self, airframe: Airframe, params: PlanParams) -> None:
        self.airframe, self.params = airframe, params
        for (a, p, _), planner in _SOLVERS.items():  # a flight's plans do not depend on the flights before it
            if (a, p) == (airframe, params):
                planner.forget()

    def planner(self, form: str) -> CyclePlanner:
        key = (self.airframe, self.params, form)
        planner = _SOLVERS.get(key)
        if planner is None:
            planner = _SOLVERS[key] = CyclePlanner(self.airframe, form, self.params)
        return planner

    def solve(self, form: str, values: Sequence[float],
              drag_factor: float) -> tuple[CycleFamily | None, float, float]:
        """(the family or None, wall seconds, CPU seconds of this process) of one solve."""
        start, cpu = time.perf_counter(), time.process_time()
        family = self.planner(form).solve(values, drag_factor)
        return family, time.perf_counter() - start, time.process_time() - cpu


_SOLVERS: dict[tuple[Airframe, PlanParams, str], CyclePlanner] = {}


def _serve(conn: Any, airframe: Airframe, params: PlanParams, forms: tuple[str, ...]) -> None:  # pragma: no cover
    solver = _Solver(airframe, params)
    for form in forms:  # built before the flight: a solve in flight is then a re-solve
        solver.planner(form)
    conn.send(("ready",))
    while True:
        message = conn.recv()
        if message[0] == "stop":
            return
        _, ident, form, values, drag = message
        try:
            conn.send((ident, *solver.solve(form, values, drag), None))
        except Exception as err:  # a failed solve is an answer: the loop keeps its plan
            conn.send((ident, None, 0.0, 0.0, f"{type(err).__name__}: {err}"))


@dataclass
class SolveStats:
    """Wall seconds per solve (building the solver included the first time), and how many were late or failed."""

    seconds: list[float] = field(default_factory=list)
    cpu_s: float = 0.0  # the solves' CPU seconds, in whichever process they ran
    late: int = 0
    failed: int = 0
    errors: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        s = sorted(self.seconds)
        pick = (lambda q: s[min(len(s) - 1, int(q * len(s)))]) if s else (lambda q: None)
        return {"solves": len(s), "median_s": statistics.median(s) if s else None, "p99_s": pick(0.99),
                "max_s": s[-1] if s else None, "cpu_s": self.cpu_s, "late": self.late, "failed": self.failed,
                "errors": self.errors[:5]}


class PlanWorker:
    def __init__(self, airframe: Airframe, params: PlanParams, mode: str = "process", latency_s: float = 1.0,
                 wait: bool = True, forms: Sequence[str] = (), ready_timeout_s: float = 300.0) -> None:
        """``forms``: the profile forms whose solvers are built first; in a process the constructor
        waits (up to ``ready_timeout_s``) until they are, so no solve in flight builds one."""
        if mode not in ("process", "inline"):
            raise ValueError(f"plan worker mode must be process or inline, got {mode!r}")
        self.mode, self.latency_s, self.wait = mode, latency_s, wait
        self.stats = SolveStats()
        self._ident = 0
        self._pending: tuple[int, float] | None = None  # (ident, due time)
        self._inline_answer: tuple[CycleFamily | None, float, float, str | None] | None = None
        self._early: tuple[int, Any, float, float, str | None] | None = None  # an answer received before its due time
        self._overdue = False  # polled at or after the due time without an answer (real time)
        if mode == "inline":
            self._solver = _Solver(airframe, params)
            self._conn = None
            self._process = None
        else:
            context = mp.get_context("spawn")
            self._conn, child = context.Pipe()
            self._process = context.Process(target=_serve, args=(child, airframe, params, tuple(forms)),
                                            daemon=True, name="soar-planner")
            self._process.start()
            child.close()
            if not self._conn.poll(ready_timeout_s) or self._conn.recv() != ("ready",):
                self.close()
                raise RuntimeError(f"the planner's process was not ready within {ready_timeout_s:g} s")

    @property
    def busy(self) -> bool:
        return self._pending is not None

    def request(self, t: float, form: str, values: Sequence[float], drag_factor: float = 1.0) -> bool:
        """Ask for a family at vehicle time ``t``; False (ignored) while another is in flight."""
        if self._pending is not None:
            return False
        self._ident += 1
        self._pending = (self._ident, t + self.latency_s)
        values = [float(v) for v in values]
        if self._conn is None:
            self._inline_answer = (*self._solver.solve(form, values, float(drag_factor)), None)
        else:
            self._conn.send(("solve", self._ident, form, values, float(drag_factor)))
        return True

    def poll(self, t: float) -> tuple[bool, CycleFamily | None]:
        """(answered, family): the answer once it is due (None: the solve found no loop or failed)."""
        if self._pending is None:
            return False, None
        ident, due = self._pending
        if self._conn is None:
            if t < due:
                return False, None
            family, seconds, cpu, error = self._inline_answer
            return self._answer(family, seconds, cpu, error, late=False)
        if self._early is None and self._conn.poll(0):
            self._early = self._conn.recv()
        if t < due:
            return False, None
        if self._early is None:
            if not self.wait:
                self._overdue = True  # real time: fly on, and count it late when it comes
                return False, None
            self._early = self._conn.recv()  # lockstep: the vehicle waits for us, and so do we
        got, family, seconds, cpu, error = self._early
        self._early = None
        assert got == ident, "plan worker: answers out of order"
        return self._answer(family, seconds, cpu, error, self._overdue)

    def _answer(self, family: CycleFamily | None, seconds: float, cpu: float, error: str | None,
                late: bool) -> tuple[bool, CycleFamily | None]:
        self._pending = None
        self._inline_answer = None
        self._overdue = False
        self.stats.seconds.append(seconds)
        self.stats.cpu_s += cpu
        if late:
            self.stats.late += 1
        if family is None:
            self.stats.failed += 1
            if error:
                self.stats.errors.append(error)
        return True, family

    def close(self) -> None:
        if self._process is not None and self._process.is_alive():
            try:
                self._conn.send(("stop",))
            except (BrokenPipeError, OSError):
                pass
            self._process.join(timeout=2.0)
            if self._process.is_alive():
                self._process.terminate()
        self._process = None
