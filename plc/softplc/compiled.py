"""The compiled backend: a project's numba module, its initial state, and its instances.

The initial state is the Python backend's: its module is executed once and every global,
PROGRAM instance and initial value of a frame is read into the slots (:mod:`.layout`),
so both backends start from the same values by construction. The generated module is a
file in the compile cache, and numba caches its machine code beside it.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import iectypes as t
from . import native
from .codegen import Generator
from .coercion import coerce
from .compiler import CompiledCode
from .emitter import Emitter
from .errors import StError, StRuntimeError, StTypeError
from .instance import ScanCounts
from .layout import (
    COST_BIN,
    COST_FLOAT,
    INDEX,
    LIMIT_MS,
    NOW,
    OPS_BIN,
    OPS_FLOAT,
    OPS_WORD,
    SITE,
    START_S,
    TICK,
    WALL,
    WORK,
    Layout,
    by_reference,
)
from .paths import Location, resolve
from .runtime import Faults, helpers
from .symbols import PouInfo, key
from .watchdog import (
    TICK_WORK,
    Costs,
    ScanWatchdogError,
    cpu_costs,
    modelled_us,
    watchdog_error,
)

_TIME_MASK = 0xFFFFFFFF
_SIGNATURE = "void(float64[::1], int64[::1], boolean[::1], int64)"
_EXACT = 2.0**53
"""Integers a float64 frame holds exactly: beyond, :meth:`CompiledInstance.frame_io` leaves them
to its caller."""


@dataclass
class CompiledModule:
    """What an instance of the compiled backend needs: the layout (with the model), the
    error sites, the string values by rank, the initial state, the module's file and its
    C build (None: the numba code runs, ``why_numba`` says why)."""

    layout: Layout
    faults: Faults
    strings: list[str]
    state: tuple[np.ndarray, np.ndarray, np.ndarray]
    path: Path
    library: Path | None = None
    why_numba: str = ""

    @property
    def engine(self) -> str:
        """What runs the scans: ``C`` or ``numba``."""
        return "numba" if self.library is None else "C"

    def usable(self) -> bool:
        """Its files are still in the cache."""
        return self.path.is_file() and (self.library is None or self.library.is_file())


def generate(compiled: CompiledCode, folder: Path, name: str) -> CompiledModule:
    """Generate the numba module of a project compiled by the Python backend into
    ``folder/name.py``, and its C build where it can be made (:mod:`.native`); raises
    NotCompilableError for what the compiled backend does not take."""
    from .numba_codegen import NumbaGenerator  # imports numba: only for a new compile

    gen = NumbaGenerator(compiled.model)
    body = gen.generate()
    ns = helpers(compiled.faults)
    exec(compiled.code, ns)
    values = _initial_values(gen.layout, compiled, ns)
    strings = sorted({"", *gen.lang.strings, *(v for v in values if isinstance(v, str))})
    ranks = {s: i for i, s in enumerate(strings)}
    state = _state(gen.layout, values, ranks)
    path = folder / f"{name}.py"
    tmp = path.with_suffix(f".{os.getpid()}.tmp")  # workers may write it at once
    tmp.write_text(gen.header(ranks) + body, encoding="utf-8")
    tmp.replace(path)
    programs = [pou.py for pou in gen.layout.programs]
    library, why = native.build(path, programs)
    return CompiledModule(gen.layout, gen.faults, strings, state, path, library, why)


def _initial_values(layout: Layout, compiled: CompiledCode, ns: dict) -> dict[int, object]:
    """Slot → initial value, from the executed Python module."""
    values: dict[int, object] = {}
    for var, slot in layout.globals.items():
        _flatten(layout, layout.model.var_type(var), ns[var.py], slot, values)
    for pou, slot in layout.programs.items():
        _flatten(layout, pou.type, ns[f"prg_{key(pou.name)}"], slot, values)
    for var, (_, slot) in layout.frames.items():
        gen = Generator(compiled.model, compiled.faults)
        gen.out = Emitter()
        gen.declare(1, "x", var)
        exec("def _initial():\n" + "\n".join(gen.out.lines) + "\n    return x\n", ns)
        _flatten(layout, layout.model.var_type(var), ns["_initial"](), slot, values)
    return values


def _flatten(layout: Layout, typ: t.IecType, value: object, slot: int, out: dict) -> None:
    base = t.base_of(typ)
    if isinstance(base, t.Elementary):
        out[slot] = value
    elif isinstance(base, t.ArrayType):
        size = layout.size(base.element)
        for i, element in enumerate(value):
            _flatten(layout, base.element, element, slot + i * size, out)
    else:
        for name, (offset, ftype, var) in layout.members(base).items():
            if var is None or not by_reference(var, layout.model):
                _flatten(layout, ftype, getattr(value, name), slot + offset, out)


def _state(layout: Layout, values: dict[int, object], ranks: dict[str, int]) -> tuple:
    F = np.zeros(layout.top, np.float64)
    K = np.zeros(layout.top, np.int64)
    B = np.zeros(layout.top, np.bool_)
    for slot, value in values.items():
        if isinstance(value, bool):
            B[slot] = value
        elif isinstance(value, float):
            F[slot] = value
        else:
            K[slot] = ranks[value] if isinstance(value, str) else value
    return F, K, B


def load_module(module: CompiledModule) -> object:
    """Import the generated module (numba loads its cached machine code when it can)."""
    name = f"dphil_softplc_{module.path.stem}"
    loaded = sys.modules.get(name)
    if loaded is None:
        spec = importlib.util.spec_from_file_location(name, module.path)
        loaded = importlib.util.module_from_spec(spec)
        sys.modules[name] = loaded
        try:
            spec.loader.exec_module(loaded)
        except BaseException:
            del sys.modules[name]
            raise
    return loaded


def entry(module: CompiledModule, program: PouInfo) -> object:
    """The compiled body of PROGRAM ``program``."""
    function = getattr(load_module(module), program.py)
    if not function.signatures:
        function.compile(_SIGNATURE)
    return function


class CompiledBudget:
    """The scan budget of a compiled instance, in its registers (see :mod:`.watchdog`)."""

    def __init__(self, F: np.ndarray, K: np.ndarray, limit_ms: float, costs: Costs | None) -> None:
        self._F = F
        self._K = K
        self.limit_ms = limit_ms
        self.costs = costs

    @property
    def limit_ms(self) -> float:
        return float(self._F[LIMIT_MS])

    @limit_ms.setter
    def limit_ms(self, value: float) -> None:
        self._F[LIMIT_MS] = value

    @property
    def costs(self) -> Costs | None:
        return (
            None if self._F[WALL] else tuple(float(c) for c in self._F[COST_BIN : COST_FLOAT + 1])
        )

    @costs.setter
    def costs(self, value: Costs | None) -> None:
        self._F[WALL] = value is None
        if value is not None:
            self._F[COST_BIN : COST_FLOAT + 1] = value

    def spent_ms(self) -> float:
        """What the scan has used of its budget so far (ms)."""
        K = self._K
        if self._F[WALL]:
            return (time.perf_counter() - self._F[START_S]) * 1000.0
        costs = self.costs
        ops_us = modelled_us((K[OPS_BIN], K[OPS_WORD], K[OPS_FLOAT]), costs)
        return max(ops_us, (K[WORK] + TICK_WORK - K[TICK]) * costs[1]) / 1000.0


class _Ints:
    """The integer slots as Python ints (``slot()`` holders)."""

    __slots__ = ("a",)

    def __init__(self, a: np.ndarray) -> None:
        self.a = a

    def __getitem__(self, i: int) -> int:
        return int(self.a[i])

    def __setitem__(self, i: int, value: int) -> None:
        self.a[i] = value


class _Bools(_Ints):
    def __getitem__(self, i: int) -> bool:
        return bool(self.a[i])


class _Strings(_Ints):
    __slots__ = ("ranks", "values")

    def __init__(self, a: np.ndarray, values: list[str]) -> None:
        super().__init__(a)
        self.values = values
        self.ranks = {s: i for i, s in enumerate(values)}

    def __getitem__(self, i: int) -> str:
        return self.values[self.a[i]]

    def __setitem__(self, i: int, value: str) -> None:
        rank = self.ranks.get(value)
        if rank is None:
            raise StTypeError(f"STRING {value!r} is none of the program's string values")
        self.a[i] = rank


class CompiledInstance(ScanCounts):
    """A running PROGRAM on the compiled backend; the interface of ``ProgramInstance``."""

    def __init__(self, project, program: PouInfo, cycle_ms: int, module: CompiledModule) -> None:
        self.project = project
        self.cycle_ms = int(cycle_ms)
        self.time_ms = 0
        self._module = module
        self._layout = module.layout
        program = module.layout.model.pous[key(program.name)]  # the module's own model
        self._program = program
        self._faults = module.faults
        self.F, self.K, self.B = (a.copy() for a in module.state)
        self._base = module.layout.programs[program]
        if module.library is None:
            body, F, K, B, base = entry(module, program), self.F, self.K, self.B, self._base
            self._run = lambda: body(F, K, B, base)
        else:
            self._run = native.scanner(
                module.library, program.py, self.F, self.K, self.B, self._base
            )
        self.budget = CompiledBudget(self.F, self.K, 3.0 * self.cycle_ms, cpu_costs("PM591"))
        self._views = {
            "F": self.F,
            "B": _Bools(self.B),
            "K": _Ints(self.K),
            "S": _Strings(self.K, module.strings),
        }
        self._locations: dict[str, tuple[object, int, t.IecType]] = {}

    def scan(self, now_ms: int | None = None) -> None:
        """Run one scan; ``now_ms`` sets the PLC time of this scan instead of advancing it."""
        self.time_ms = self.time_ms + self.cycle_ms if now_ms is None else int(now_ms)
        K, F = self.K, self.F
        K[NOW] = self.time_ms & _TIME_MASK
        K[OPS_BIN] = K[OPS_WORD] = K[OPS_FLOAT] = K[WORK] = 0
        K[TICK] = TICK_WORK
        K[SITE] = -1  # a fault no helper located is an internal one
        if F[WALL]:
            F[START_S] = time.perf_counter()
        try:
            self._run()
        except Exception as exc:
            raise self._fault(exc) from None

    def _fault(self, exc: Exception) -> StError:
        """The StError of the fault ``exc``, at the site its helper wrote."""
        site_id = int(self.K[SITE])
        if site_id < 0:
            return StRuntimeError(f"internal fault {type(exc).__name__}: {exc}")
        site = self._faults.sites[site_id]
        if isinstance(exc, ScanWatchdogError):
            return watchdog_error(site, self.budget.limit_ms, self.budget.costs)
        if isinstance(exc, IndexError):
            indices = self.K[INDEX : INDEX + len(site.dims)].tolist()
            self._faults.out_of_bounds(site_id, *indices)
        if isinstance(exc, ZeroDivisionError):
            return self._faults.at_site(site_id, "division by zero")
        return self._faults.at_site(site_id, f"arithmetic fault ({exc})")

    @property
    def last_scan_counts(self) -> tuple[int, int, int]:
        K = self.K
        return K.item(OPS_BIN), K.item(OPS_WORD), K.item(OPS_FLOAT)

    def variables(self) -> dict[str, str]:
        return self.project.variables(self._program.name)

    def scatter_reals(self, paths: list[str]) -> Callable[[list[float]], None]:
        """As :meth:`ProgramInstance.scatter_reals`, in one array store."""
        index = np.array([self.slot(path)[1] for path in paths], np.int64)
        F = self.F

        def put(values: list[float]) -> None:
            with np.errstate(over="ignore"):  # beyond the REAL range: an infinity, as f32
                F[index] = np.array(values, np.float64).astype(np.float32)

        return put

    def scatter_bools(self, paths: list[str]) -> Callable[[list[bool]], None]:
        """As :meth:`ProgramInstance.scatter_bools`, in one array store."""
        index = np.array([self.slot(path)[1] for path in paths], np.int64)
        B = self.B

        def put(values: list[bool]) -> None:
            B[index] = values

        return put

    def frame_io(
        self,
        inputs: list[tuple[str, int]],
        outputs: list[tuple[str, int]],
        sizes: tuple[int, int],
    ) -> tuple[
        Callable[[np.ndarray], int],
        Callable[[], np.ndarray],
        Callable[[np.ndarray | None, int], np.ndarray | int] | None,
    ]:
        """Frame I/O in one compiled call each way (:mod:`plc.softplc.frame_io`, or its C
        twins), and on C a scan between them in one call.

        Parameters
        ----------
        inputs : list of (path, slot)
            REAL, BOOL and plain integer variables, each with its slot in an input frame.
        outputs : list of (path, slot)
            REAL, BOOL and integer variables, each with its slot in an output frame.
        sizes : (int, int)
            The lengths of an input and an output frame.

        Returns
        -------
        put, get : callable
            ``put(frame)`` stores the inputs as :meth:`scatter_reals` and
            :meth:`scatter_bools` do, and each integer in order, rounded half to even,
            while it is within its type's bounds (and ±2**53); it returns the position
            among the integer inputs of the first it did not store, or -1. ``get()``
            returns a new output frame: the outputs in their slots, NaN elsewhere.
        cycle : callable or None
            ``cycle(frame, now_ms)``: ``put(frame)`` (unless None), ``scan(now_ms)`` and
            ``get()``; where ``put`` leaves an integer, it returns that one's position
            instead, and scans not. None where the numba code runs.
        """
        views = {id(v): k for k, v in self._views.items()}
        bounds: tuple[list[float], list[float]] = ([], [])

        def split(pairs: list[tuple[str, int]], bounded: bool) -> dict[str, tuple]:
            kinds: dict[str, list[tuple[int, int]]] = {"F": [], "B": [], "K": []}
            for path, at in pairs:
                holder, item, typ = self.slot(path)
                kind = views[id(holder)]
                if kind not in kinds:
                    raise StTypeError(f"'{path}' is a STRING: no frame slot holds it")
                kinds[kind].append((item, at))
                if bounded and kind == "K":
                    base = t.base_of(typ)
                    bounds[0].append(max(float(base.lo), -_EXACT))
                    bounds[1].append(min(float(base.hi), _EXACT))
            return {
                k: tuple(np.array([pair[j] for pair in c], np.int64) for j in (0, 1))
                for k, c in kinds.items()
            }

        i, o = split(inputs, True), split(outputs, False)
        lo, hi = (np.array(b, np.float64) for b in bounds)
        if self._module.library is not None:
            state = (self.F, self.K, self.B)
            frames = native.NativeFrames(
                self._module.library, state, i, o, (lo, hi), sizes, self._program.py, self._base
            )

            def cycle(frame: np.ndarray | None, now_ms: int) -> np.ndarray | int:
                self.time_ms = int(now_ms)
                try:
                    return frames.cycle(frame, self.time_ms & _TIME_MASK)
                except Exception as exc:
                    raise self._fault(exc) from None

            return frames.put, frames.get, cycle
        from .frame_io import get_frame, put_frame  # numba

        F, B, K = self.F, self.B, self.K
        blank = np.full(sizes[1], np.nan)

        def put(frame: np.ndarray) -> int:
            return put_frame(frame, F, *i["F"], B, *i["B"], K, *i["K"], lo, hi)

        def get() -> np.ndarray:
            out = blank.copy()
            get_frame(out, F, *o["F"], B, *o["B"], K, *o["K"])
            return out

        return put, get, None

    def gather(self, paths: list[str]) -> tuple[list[str], Callable[[], list]]:
        """As :meth:`ProgramInstance.gather`: REALs, then BOOLs, then integers, each kind
        read in one call, then any STRING."""
        kinds: dict[str, list[tuple[str, int]]] = {"F": [], "B": [], "K": [], "S": []}
        for path in paths:
            holder, slot, _ = self.slot(path)
            view = next(k for k, v in self._views.items() if v is holder)
            kinds[view].append((path, slot))
        order = [path for view in "FBKS" for path, _ in kinds[view]]
        iF, iB, iK = (np.array([s for _, s in kinds[v]], np.int64) for v in "FBK")
        F, B, K, strings = self.F, self.B, self.K, self._views["S"]
        texts = [s for _, s in kinds["S"]]

        def values() -> list:
            out = F[iF].tolist() + B[iB].tolist() + K[iK].tolist()
            return out + [strings[s] for s in texts] if texts else out

        return order, values

    def slot(self, path: str) -> tuple[object, int, t.IecType]:
        """As :meth:`ProgramInstance.slot`: ``holder[key]`` is the scalar ``path``."""
        found = self._locations.get(path)
        if found is None:
            loc: Location = resolve(self._layout.model, self._program, path)
            base = t.base_of(loc.type)
            if not isinstance(base, t.Elementary):
                raise StTypeError(f"'{path}' is a {loc.type}, not a scalar")
            view = {"real": "F", "bool": "B", "string": "S"}.get(base.kind, "K")
            slot = self._layout.slot_of(self._program, loc)
            found = self._locations[path] = (self._views[view], slot, loc.type)
        return found

    def __getitem__(self, path: str) -> bool | int | float | str:
        holder, slot, _ = self.slot(path)
        value = holder[slot]
        return float(value) if holder is self.F else value

    def __setitem__(self, path: str, value: object) -> None:
        holder, slot, typ = self.slot(path)
        holder[slot] = coerce(value, typ, path)
