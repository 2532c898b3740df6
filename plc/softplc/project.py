"""The public objects: a compiled ``Project`` and its running ``ProgramInstance``."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path

from . import compile_cache, native
from . import iectypes as t
from .coercion import coerce
from .compiled import CompiledInstance, CompiledModule, generate
from .compiler import CompiledCode, compile_sources
from .dialects import BACKENDS, DEFAULT_DIALECT, check_dialect
from .errors import NotCompilableError, StError, StNameError, StTypeError
from .instance import ScanCounts
from .parser import parse_source
from .paths import Location, resolve, scalar_paths
from .runtime import helpers, round_real
from .source import is_source_text, load_sources
from .symbols import PouInfo, key
from .values import unpack_ops
from .watchdog import ScanBudget, cpu_costs

_TIME_MASK = 0xFFFFFFFF


def compile_st(
    spec: str | Path, dialect: str = DEFAULT_DIALECT, backend: str | None = None
) -> Project:
    """Compile ST: a folder (all ``*.st`` inside, sorted), an ``.st`` file, or ST source text.

    ``dialect`` (``codesys`` or ``iec``) says how untyped real literals are typed in
    calculations (see :mod:`plc.softplc.dialects`). ``backend`` (:data:`BACKENDS`) says
    what runs the scans; a program the compiled backend does not take runs on the Python
    one (``Project.backend`` says which, ``Project.fallback`` why). Sources read from
    files are compiled once and then loaded from the compile cache
    (:mod:`plc.softplc.compile_cache`).

    Raises
    ------
    StError
        StSyntaxError, StTypeError or StNameError with the file, line and column.
    """
    if backend is None:
        backend = "python" if is_source_text(spec) else "compiled"
    try:
        check_dialect(dialect)
        if backend not in BACKENDS:
            raise ValueError(f"unknown ST backend {backend!r} (one of {', '.join(BACKENDS)})")
    except ValueError as exc:
        raise StError(str(exc)) from None
    try:
        return _compile(spec, dialect, backend)
    except StError:
        raise
    except (OSError, UnicodeDecodeError) as exc:
        raise StError(f"cannot read ST sources: {exc}") from exc
    except Exception as exc:  # a compiler bug must still surface as an StError
        raise StError(f"internal compiler error: {type(exc).__name__}: {exc}") from exc


def _compile(spec: str | Path, dialect: str, backend: str) -> Project:
    sources = load_sources(spec)
    text = is_source_text(spec)

    def python() -> CompiledCode:
        entry = compile_cache.cache_key(sources, dialect, "python")
        compiled = None if text else compile_cache.load(entry)
        if compiled is None:
            parse = parse_source if text else partial(compile_cache.parsed, parse=parse_source)
            compiled = compile_sources(sources, dialect, parse)
            if not text:
                compile_cache.store(entry, compiled)
        return compiled

    if backend == "python":
        return Project(python())
    entry = compile_cache.cache_key(sources, dialect, f"{backend}:{native.flavour()}")
    module = compile_cache.load_module(entry)
    if module is not None:  # the Python backend's compile only if asked for
        return Project(python, module)
    compiled = python()
    folder = compile_cache.cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        module = generate(compiled, folder, entry)
    except NotCompilableError as exc:
        return Project(compiled, fallback=str(exc))
    except OSError as exc:  # the module is a file of the compile cache
        return Project(compiled, fallback=f"compile cache not writable: {exc}")
    compile_cache.store_module(entry, module)
    return Project(compiled, module)


class Project:
    """A compiled ST project, from which independent program instances are made.

    ``python`` is the Python backend's compile, or what makes it when it is first needed
    (the compiled backend, loaded from the cache, does not need it to run).
    """

    def __init__(
        self,
        python: CompiledCode | Callable[[], CompiledCode],
        module: CompiledModule | None = None,
        fallback: str = "",
    ) -> None:
        self._python = python
        self._module = module
        self.model = python.model if module is None else module.layout.model
        self.backend = "python" if module is None else "compiled"
        self.fallback = fallback

    @property
    def engine(self) -> str:
        """What runs the scans: ``C`` or ``numba`` (the compiled backend, see
        :mod:`.native`), or ``python``."""
        return "python" if self._module is None else self._module.engine

    @property
    def _compiled(self) -> CompiledCode:
        if callable(self._python):
            self._python = self._python()
        return self._python

    @property
    def python_source(self) -> str:
        """The Python backend's generated module."""
        return self._compiled.source

    @property
    def compiled_source(self) -> str | None:
        """The compiled backend's generated module, if it runs this project."""
        return None if self._module is None else self._module.path.read_text(encoding="utf-8")

    @property
    def programs(self) -> list[str]:
        """Names of the PROGRAMs of the project."""
        return [p.name for p in self.model.pous.values() if p.kind == "PROGRAM"]

    def program(self, name: str) -> PouInfo:
        pou = self.model.pous.get(key(name))
        if pou is None or pou.kind != "PROGRAM":
            raise StNameError(f"no PROGRAM '{name}' (programs: {', '.join(self.programs)})")
        return pou

    def instance(self, program: str, cycle_ms: int = 10) -> ProgramInstance | CompiledInstance:
        """A fresh instance of PROGRAM ``program`` (own globals and state)."""
        if self._module is not None:
            return CompiledInstance(self, self.program(program), cycle_ms, self._module)
        return ProgramInstance(self, self.program(program), cycle_ms)

    def variables(self, program: str) -> dict[str, str]:
        """Every addressable scalar path of an instance of ``program`` → IEC type name.

        Globals appear as ``GVL.name``, program variables bare, FB members, STRUCT fields
        and array elements as ``fb.member``, ``st.field``, ``arr[3]``, ``m[1,2]``.
        """
        model = self.model
        out: dict[str, str] = {}
        for gvl in model.gvls.values():
            for var in gvl.vars.values():
                prefix = f"{gvl.name}.{var.name}"
                out.update(_typed_paths(model, prefix, model.var_type(var)))
        for var in self.program(program).vars.values():
            if var.kind != "VAR_TEMP":
                out.update(_typed_paths(model, var.name, model.var_type(var)))
        return out


def _typed_paths(model, prefix: str, typ: t.IecType) -> dict[str, str]:
    return {path: str(t.base_of(leaf)) for path, leaf in scalar_paths(model, prefix, typ)}


class ProgramInstance(ScanCounts):
    """A running PROGRAM with its own globals, FB states and PLC clock.

    ``scan()`` first advances ``time_ms`` by ``cycle_ms``, then executes the program once
    with that time: the first scan runs at ``time_ms == cycle_ms``. Timers (TON, ...) and
    ``TIME()`` read the time of the scan being executed.

    A scan past its budget raises :class:`StWatchdogError` at the loop where it ran out;
    the budget is 3 × ``cycle_ms`` of modelled PM591 time (the default task's E2) until
    :meth:`set_budget` says otherwise.
    """

    def __init__(self, project: Project, program: PouInfo, cycle_ms: int) -> None:
        compiled = project._compiled
        self.project = project
        self.cycle_ms = int(cycle_ms)
        self.time_ms = 0
        self._model = compiled.model
        self._program = program
        self._faults = compiled.faults
        self._ns = helpers(compiled.faults)
        self.budget = ScanBudget(self._ns, compiled.faults, 3.0 * self.cycle_ms, cpu_costs("PM591"))
        self._begin = self.budget.begin
        exec(compiled.code, self._ns)
        self._root = self._ns[f"prg_{key(program.name)}"]
        self._body = self._root.body
        self._ops = 0
        self._locations: dict[str, Location] = {}

    def scan(self, now_ms: int | None = None) -> None:
        """Run one scan; ``now_ms`` sets the PLC time of this scan instead of advancing it."""
        self.time_ms = self.time_ms + self.cycle_ms if now_ms is None else int(now_ms)
        ns = self._ns
        ns["_NOW"] = self.time_ms & _TIME_MASK
        ns["_OPS"] = 0
        self._begin()
        try:
            self._body()
        except StError:
            raise
        except Exception as exc:  # any fault of the generated code becomes an ST error
            raise self._faults.translate(exc) from None
        finally:
            self._ops = ns["_OPS"]

    @property
    def last_scan_counts(self) -> tuple[int, int, int]:
        """:attr:`last_scan_ops` as a tuple (binary, word, float), for the task's hot path."""
        return unpack_ops(self._ops)

    def variables(self) -> dict[str, str]:
        """Every addressable scalar path → IEC type name (see ``Project.variables``)."""
        return self.project.variables(self._program.name)

    def _location(self, path: str) -> Location:
        loc = self._locations.get(path)
        if loc is None:
            loc = self._locations[path] = resolve(self._model, self._program, path)
        return loc

    def _holder(self, loc: Location) -> tuple[object, bool, str | int]:
        obj: object = self._ns if loc.in_ns else self._root
        is_attr, item = loc.steps[0]
        for next_attr, next_item in loc.steps[1:]:
            obj = getattr(obj, item) if is_attr else obj[item]
            is_attr, item = next_attr, next_item
        return obj, is_attr, item

    def __getitem__(self, path: str) -> bool | int | float | str:
        loc = self._location(path)
        if not isinstance(t.base_of(loc.type), t.Elementary):
            raise StTypeError(f"'{path}' is a {loc.type}, not a scalar")
        obj, is_attr, item = self._holder(loc)
        return getattr(obj, item) if is_attr else obj[item]

    def __setitem__(self, path: str, value: object) -> None:
        loc = self._location(path)
        coerced = coerce(value, loc.type, path)
        obj, is_attr, item = self._holder(loc)
        if is_attr:
            setattr(obj, item, coerced)
        else:
            obj[item] = coerced

    def scatter_reals(self, paths: list[str]) -> Callable[[list[float]], None]:
        """A function storing floats into the REAL variables ``paths``, rounded to float32."""
        return self._scatter(paths, round_real)

    def scatter_bools(self, paths: list[str]) -> Callable[[list[bool]], None]:
        """A function storing truth values into the BOOL variables ``paths``."""
        return self._scatter(paths, bool)

    def _scatter(self, paths: list[str], convert: Callable) -> Callable[[list], None]:
        slots = [self.slot(path)[:2] for path in paths]

        def put(values: list) -> None:
            for (holder, item), value in zip(slots, values, strict=True):
                holder[item] = convert(value)

        return put

    def gather(self, paths: list[str]) -> tuple[list[str], Callable[[], list]]:
        """The scalar ``paths`` in the order a function then returns their values."""
        slots = [self.slot(path)[:2] for path in paths]
        return list(paths), lambda: [holder[item] for holder, item in slots]

    def slot(self, path: str) -> tuple[object, str | int, t.IecType]:
        """Where scalar ``path`` lives, for fast repeated I/O: ``holder[key]`` is the variable.

        Returns (holder, key, IEC type); a value stored there must already be coerced.
        """
        loc = self._location(path)
        if not isinstance(t.base_of(loc.type), t.Elementary):
            raise StTypeError(f"'{path}' is a {loc.type}, not a scalar")
        obj, is_attr, item = self._holder(loc)
        return (Attributes(obj) if is_attr else obj), item, loc.type


class Attributes:
    """The attributes of ``obj`` as items: ``a[name]`` is ``obj.name``."""

    __slots__ = ("obj",)

    def __init__(self, obj: object) -> None:
        self.obj = obj

    def __getitem__(self, name: str) -> object:
        return getattr(self.obj, name)

    def __setitem__(self, name: str, value: object) -> None:
        setattr(self.obj, name, value)
