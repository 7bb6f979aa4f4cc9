"""Every public function, class and method has a numpydoc docstring and full type hints.

In the style of python-control's ``tests/docstrings_test.py``: the public names are those in
each module's ``__all__``; a function documents every parameter under ``Parameters`` and, unless
it returns None, has a ``Returns`` (or ``Yields``) section; a class documents its constructor
parameters under ``Parameters`` or ``Attributes``. Signatures are fully annotated.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re

import pytest
from numpydoc.docscrape import NumpyDocString

import ndclab


def _modules():
    for info in pkgutil.walk_packages(ndclab.__path__, "ndclab."):
        leaf = info.name.rsplit(".", 1)[-1]
        if leaf.startswith("_") or info.ispkg:
            continue
        yield importlib.import_module(info.name)


def _public_objects():
    for mod in _modules():
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            if getattr(obj, "__module__", None) != mod.__name__:
                continue  # documented in its home module
            if inspect.isclass(obj):
                yield f"{mod.__name__}.{name}", obj
                for mname, meth in vars(obj).items():
                    if mname.startswith("_") or not inspect.isfunction(meth):
                        continue
                    yield f"{mod.__name__}.{name}.{mname}", meth
            elif inspect.isfunction(obj):
                yield f"{mod.__name__}.{name}", obj


OBJECTS = dict(_public_objects())


def _documented(doc: NumpyDocString, *sections: str) -> set[str]:
    names: set[str] = set()
    for sec in sections:
        for p in doc[sec]:
            for n in re.split(r",\s*", p.name):
                names.add(n.strip().lstrip("*"))
    return names


def _params(func) -> list[inspect.Parameter]:
    sig = inspect.signature(func)
    return [p for p in sig.parameters.values() if p.name not in ("self", "cls")]


def docstring_problems(qualname: str, obj) -> list[str]:
    """What is missing from the docstring and the annotations of `obj` (empty: fine)."""
    text = inspect.getdoc(obj) if not inspect.isclass(obj) else obj.__doc__
    if not (text or "").strip():
        return ["no docstring"]
    if inspect.isclass(obj) and text.startswith(obj.__name__ + "("):
        return ["no docstring (only the dataclass signature)"]
    problems = []
    try:
        doc = NumpyDocString(inspect.cleandoc(text))
    except Exception as exc:  # noqa: BLE001 - any parse failure is a docstring defect
        return [f"numpydoc cannot parse it: {exc}"]
    if inspect.isclass(obj):
        if dataclasses.is_dataclass(obj):
            fields = {f.name for f in dataclasses.fields(obj) if f.init}
        elif "__init__" in vars(obj):
            fields = {p.name for p in _params(obj.__init__)}
        else:
            fields = set()
        fields -= {"args", "kwargs"}
        missing = fields - _documented(doc, "Parameters", "Attributes", "Other Parameters")
        if missing:
            problems.append(f"Parameters/Attributes do not document {sorted(missing)}")
        return problems
    params = _params(obj)
    missing = {p.name for p in params} - _documented(doc, "Parameters", "Other Parameters")
    if missing:
        problems.append(f"Parameters does not document {sorted(missing)}")
    ann = inspect.get_annotations(obj)
    unhinted = [p.name for p in params if p.name not in ann]
    if unhinted:
        problems.append(f"no type hint on {unhinted}")
    if "return" not in ann:
        problems.append("no return annotation")
    elif ann["return"] not in (None, "None") and not (doc["Returns"] or doc["Yields"]):
        problems.append("no Returns section")
    return problems


@pytest.mark.parametrize("qualname", sorted(OBJECTS))
def test_public_docstring(qualname):
    problems = docstring_problems(qualname, OBJECTS[qualname])
    assert not problems, f"{qualname}: " + "; ".join(problems)


def test_checker_catches_a_bad_docstring():
    def f(a: int, b) -> int:
        """Do something.

        Parameters
        ----------
        a : int
            First.
        """
        return a

    problems = docstring_problems("f", f)
    assert any("['b']" in p for p in problems) and any("type hint" in p for p in problems)
    assert any("Returns" in p for p in problems)
