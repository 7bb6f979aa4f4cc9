"""The table runner shared by the bad-input tests (``tests/test_bad_input_*.py``, issue #15).

Each room's test module keeps its own table (valid arguments, bad values, ``EXEMPT``,
``XFAIL``) and test functions; this module holds what they share: the ``Case`` record and its
builder (``case_adder``), the standard bad values, the list of a room's public callables and
the checks the tests run. Not a test module itself (no ``test_`` prefix); the test modules
import it as ``from bad_input_table import ...`` (pytest puts ``tests/`` on ``sys.path``).
"""

from __future__ import annotations

import inspect
import math
import re
import warnings
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

import pytest

NAN, INF = math.nan, math.inf
T, V = TypeError, ValueError

# ----------------------------------------------------------------- standard bad values
#: Not a number at all: a string number, None, a list, a bool.
NOT_REAL = [("1", T), (None, T), ([1.0], T), (True, T)]
REAL = NOT_REAL + [(NAN, V), (INF, V), (-INF, V)]  # finite, any sign
NONNEG = NOT_REAL + [(NAN, V), (INF, V), (-1.0, V)]
POS = NONNEG + [(0.0, V)]
FLAG = [("yes", T), (None, T), (2, T)]


def ints(low: int | None, high: int | None, none_ok: bool = False) -> list:
    """Bad values for an int in ``[low, high]``."""
    bad = [("1", T), (1.5, T), (True, T)] + ([] if none_ok else [(None, T)])
    bad += [] if low is None else [(low - 1, V)]
    return bad + ([] if high is None else [(high + 1, V)])


# ----------------------------------------------------------------- the table
@dataclass(frozen=True)
class Case:
    """``func(**{**valid, param: bad})`` raises `exc` with a message matching `match`."""

    func: object
    valid: dict
    param: str
    bad: object
    exc: type
    match: str
    label: str  # the bad value's part of the test id

    @property
    def name(self) -> str:
        return f"{self.func.__module__.rsplit('.', 1)[-1]}.{self.func.__qualname__}"

    @property
    def id(self) -> str:
        return f"{self.name}-{self.param}-{self.label}"


def case_adder(cases: list[Case], label: Callable[[object], str]) -> Callable[..., None]:
    """The ``add(func, valid, param, bads, match=None)`` of a table: it appends to `cases`,
    naming each bad value in the test id by ``label(bad)``."""

    def add(func, valid: dict, param: str, bads: list, match: str | None = None) -> None:
        """Add one case per ``(bad_value, exception)`` in `bads`; `match` defaults to `param`."""
        for bad, exc in bads:
            cases.append(Case(func, valid, param, bad, exc, match or rf"\b{re.escape(param)}\b",
                              label(bad)))

    return add


def xfail_params(cases: Iterable[Case], xfail: dict[str, str]) -> list:
    """One ``pytest.param`` per case, marked strict xfail where its id is in `xfail`."""
    return [pytest.param(c, id=c.id, marks=[pytest.mark.xfail(strict=True, reason=xfail[c.id])]
                         if c.id in xfail else []) for c in cases]


def call_quietly(case: Case, **override):
    """``case.func`` on its valid arguments updated by `override`, warnings ignored (design
    warnings such as UnstableDesignWarning are not the point of these tests)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return case.func(**{**case.valid, **override})


# ----------------------------------------------------------------- the checks
def check_bad_input(case: Case, call: Callable = call_quietly) -> None:
    """The bad value raises the expected exception, with a message naming the parameter."""
    assert case.param in case.match, "the regex must name the parameter"
    with pytest.raises(case.exc, match=case.match):
        call(case, **{case.param: case.bad})


def distinct_valid_calls(cases: Iterable[Case]) -> Iterator[Case]:
    """The first case of each distinct valid call (same function, same argument objects)."""
    seen = set()
    for case in cases:
        key = (id(case.func), tuple(sorted((k, id(x)) for k, x in case.valid.items())))
        if key not in seen:
            seen.add(key)
            yield case


def check_valid_calls(cases: Iterable[Case], call: Callable = call_quietly,
                      check: Callable[[Case, object], None] | None = None) -> None:
    """Every distinct valid call of the table succeeds (and passes `check` on its result)."""
    for case in distinct_valid_calls(cases):
        try:
            out = call(case)
        except Exception as err:  # pragma: no cover - the message is the point
            pytest.fail(f"{case.name}(**valid) raised {type(err).__name__}: {err}")
        if check is not None:
            check(case, out)


def check_ids_unique(cases: Iterable[Case], xfail: dict[str, str]) -> None:
    """No two cases share an id, and every `xfail` id is a case."""
    ids = [c.id for c in cases]
    assert len(ids) == len(set(ids)), sorted({i for i in ids if ids.count(i) > 1})
    assert set(xfail) <= set(ids)


def public_callables(modules: Iterable[tuple[str, object]], *, defined_here: bool = False,
                     skip_exceptions: bool = False, methods: str = "with_args") -> set[str]:
    """``short.name`` of every callable in the ``__all__`` of each ``(short, module)``, and
    ``short.Class.method`` of its classes' public methods.

    `defined_here`: only names the module defines (not re-exports); `skip_exceptions`: leave
    out exception classes. `methods`: ``"with_args"`` (functions, static and class methods
    that take arguments besides self), ``"functions"`` (plain functions only) or ``"all"``
    (functions, static and class methods).
    """
    names = set()
    for short, mod in modules:
        for attr in mod.__all__:
            obj = getattr(mod, attr)
            if not callable(obj):
                continue
            if defined_here and getattr(obj, "__module__", None) != mod.__name__:
                continue
            if skip_exceptions and inspect.isclass(obj) and issubclass(obj, Exception):
                continue
            names.add(f"{short}.{attr}")
            if inspect.isclass(obj):
                names |= {f"{short}.{attr}.{m}" for m, fn in vars(obj).items()
                          if not m.startswith("_") and _counts(fn, methods)}
    return names


def _counts(fn: object, methods: str) -> bool:
    """Whether the class attribute `fn` is a method that `public_callables` lists."""
    if methods == "functions":
        return inspect.isfunction(fn)
    if methods == "all":
        return isinstance(fn, staticmethod | classmethod) or inspect.isfunction(fn)
    fn = fn.__func__ if isinstance(fn, classmethod | staticmethod) else fn
    return inspect.isfunction(fn) and len(inspect.signature(fn).parameters) > 1


def owned(modules: Iterable[object]) -> list[tuple[str, object]]:
    """``(short name, module)`` of each module, for `public_callables`."""
    return [(mod.__name__.rsplit(".", 1)[-1], mod) for mod in modules]


def check_covered(public: set[str], tabled: set[str], exempt: dict[str, str]) -> None:
    """Each public callable is in the table or exempt (with a reason), and nothing else is."""
    missing = sorted(public - tabled - set(exempt))
    assert not missing, f"public callables in neither the table nor EXEMPT: {missing}"
    stale = sorted((set(exempt) | tabled) - public)
    assert not stale, f"table/EXEMPT names that are not public callables: {stale}"
    assert not tabled & set(exempt), f"both tabled and exempt: {sorted(tabled & set(exempt))}"
    assert all(reason.strip() for reason in exempt.values())


# ----------------------------------------------------------------- the tests
def table_tests(cases: list[Case], xfail: dict[str, str], exempt: dict[str, str],
                modules: Iterable[object], *, call: Callable = call_quietly,
                check: Callable[[Case, object], None] | None = None,
                **public: bool | str) -> tuple[Callable, ...]:
    """The four tests of a table, for its test module to bind to module-level names:

    ``test_bad_input_is_named`` (one per case, strict xfail where `xfail` says),
    ``test_valid_calls_succeed``, ``test_case_ids_are_unique`` and
    ``test_every_public_callable_is_covered`` (the callables of `modules`, listed by
    ``public_callables(owned(modules), **public)``, are in `cases` or `exempt`). `call` runs a
    case (default `call_quietly`); `check` checks the result of each valid call.
    """

    @pytest.mark.parametrize("case", xfail_params(cases, xfail))
    def test_bad_input_is_named(case: Case):
        check_bad_input(case, call)

    def test_valid_calls_succeed():
        check_valid_calls(cases, call, check)

    def test_case_ids_are_unique():
        check_ids_unique(cases, xfail)

    def test_every_public_callable_is_covered():
        check_covered(public_callables(owned(modules), **public), {c.name for c in cases}, exempt)

    return (test_bad_input_is_named, test_valid_calls_succeed, test_case_ids_are_unique,
            test_every_public_callable_is_covered)
