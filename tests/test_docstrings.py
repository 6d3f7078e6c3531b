"""Numpydoc docstrings on the library's public functions (python-control's docstring test is the
model): every function and method in a module's __all__ (commands/ and plots/ aside: they are the
command line's, documented by --help and docs/results.md) has a docstring whose Parameters section
names every parameter of its signature, and no parameter that is not there, parsed by numpydoc.

Every one is documented (0 of 489 incomplete, 2026-12-24; 362 of 486 when the test was written):
a new function must come documented. The test prints the count by module
(pytest -s); docs/architecture.md quotes it.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import warnings

from numpydoc import docscrape as numpydoc  # the test extra's (make test installs it)

import aeroarma

SKIPPED_PARTS = ("aeroarma.commands", "aeroarma.plots", "aeroarma.__main__")


def public_functions():
    """(module, qualified name, function, docstring) of each public function and method of the library."""
    for info in pkgutil.walk_packages(aeroarma.__path__, "aeroarma."):
        if info.name.startswith(SKIPPED_PARTS):
            continue
        module = importlib.import_module(info.name)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name, None)
            if getattr(obj, "__module__", None) != info.name:
                continue  # re-exported: checked where it is defined
            if inspect.isfunction(obj):
                yield info.name, name, obj, inspect.getdoc(obj)
            elif inspect.isclass(obj):
                if "__init__" in obj.__dict__:  # the class's docstring documents its constructor
                    yield info.name, name, obj.__init__, inspect.getdoc(obj)
                for attr, member in obj.__dict__.items():
                    if inspect.isfunction(member) and not attr.startswith("_"):
                        yield info.name, f"{name}.{attr}", member, inspect.getdoc(member)


def signature_parameters(function) -> list[str]:
    kinds = (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    return [name for name, p in inspect.signature(function).parameters.items()
            if name not in ("self", "cls") and not name.startswith("_") and p.kind not in kinds]


def defect(function, doc: str | None) -> str | None:
    """What is wrong with a function's docstring, or None."""
    if not doc:
        return "no docstring"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numpydoc warns of sections it does not know
        parsed = numpydoc.FunctionDoc(function, doc=doc)
    if not parsed["Summary"]:
        return "no summary line"
    documented = {n.strip() for p in parsed["Parameters"] for n in p.name.split(",")}
    parameters = signature_parameters(function)
    missing = [p for p in parameters if p not in documented]
    extra = sorted(documented - set(parameters) - {"*args", "**kwargs", ""})
    if missing:
        return f"parameters not documented: {missing}"
    if extra:
        return f"documents parameters it does not have: {extra}"
    return None


def test_public_functions_have_numpydoc_docstrings():
    functions = list(public_functions())
    bad = {(module, name): why for module, name, function, doc in functions if (why := defect(function, doc))}
    by_module: dict[str, int] = {}
    for module, _ in bad:
        by_module[module] = by_module.get(module, 0) + 1
    print(f"\n{len(bad)} of {len(functions)} public functions and methods lack a complete numpydoc docstring")
    for module, count in sorted(by_module.items(), key=lambda kv: -kv[1])[:15]:
        print(f"  {count:4d}  {module}")
    assert not bad, f"{len(bad)} public functions lack complete numpydoc docstrings: {sorted(bad.items())[:10]}"


def test_the_check_tells_a_good_docstring_from_a_bad_one():
    def documented(mach: float, dt: float = 1e-3) -> float:
        """The step in chords.

        Parameters
        ----------
        mach : the free-stream Mach number.
        dt : the step [s].
        """
        return mach * dt

    def half(mach: float, dt: float) -> float:
        """The step.

        Parameters
        ----------
        mach : the Mach number.
        alpha : not a parameter.
        """
        return mach * dt

    assert defect(documented, inspect.getdoc(documented)) is None
    assert defect(half, inspect.getdoc(half)) == "parameters not documented: ['dt']"
    assert defect(half, None) == "no docstring"
