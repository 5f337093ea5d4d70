"""Every public function, class and method of the installed package has a docstring, and every
``>>>`` example in a docstring runs and prints what it says."""

import doctest
import importlib
import inspect
import pkgutil

import pytest

PACKAGES = tuple(f"ris_predictive_control.{name}" for name in
                 ("physics", "controller", "plant", "cosim"))
# pythonfmu is an optional (bench) dependency: its peer script is a file, not an API module
SKIP = ("ris_predictive_control.cosim.peer",)


def public_modules():
    for name in PACKAGES:
        package = importlib.import_module(name)
        yield package
        for info in pkgutil.walk_packages(package.__path__, name + "."):
            if not info.name.startswith(SKIP):
                yield importlib.import_module(info.name)


MODULES = list(public_modules())


def undocumented(module):
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj) and not inspect.getdoc(obj):
            yield f"{module.__name__}.{name}"
        if inspect.isclass(obj):
            if not obj.__doc__:
                yield f"{module.__name__}.{name}"
            for attr, member in vars(obj).items():
                if attr.startswith("_") or not inspect.isfunction(member):
                    continue
                if not inspect.getdoc(member) and not any(
                        inspect.getdoc(getattr(base, attr, None)) for base in obj.__mro__[1:]):
                    yield f"{module.__name__}.{name}.{attr}"


@pytest.mark.parametrize("module", MODULES, ids=lambda m: m.__name__)
def test_public_api_is_documented(module):
    assert module.__doc__ is not None, f"{module.__name__} has no module docstring"
    missing = list(undocumented(module))
    assert not missing, f"missing docstrings: {', '.join(missing)}"


EXAMPLES = [m for m in MODULES if doctest.DocTestFinder().find(m) and any(
    t.examples for t in doctest.DocTestFinder().find(m))]


def test_there_are_examples_to_run():
    assert len(EXAMPLES) >= 3, [m.__name__ for m in EXAMPLES]


@pytest.mark.parametrize("module", EXAMPLES, ids=lambda m: m.__name__)
def test_docstring_examples_run(module):
    failed, attempted = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert attempted and not failed, f"{failed} of {attempted} examples in {module.__name__} failed"
