"""The hand-written type stub (hrcsim/__init__.pyi) against the module itself: every public name is
in __all__ and in the stub, and every public function and method has the stub's parameters, in
the stub's order, with a default exactly where the stub says `= ...`. A parameter added to the
module and not to the stub (or the reverse) fails here, not in a user's editor."""
import ast
import inspect
from pathlib import Path

import pytest

import hrcsim

STUB = Path(hrcsim.__file__).with_suffix(".pyi")


def _stub_tree():
    return ast.parse(STUB.read_text(), filename=str(STUB))


def _stub_parameters(node):
    """(name, has_default) for each parameter of a stub function, self and cls left out."""
    a = node.args
    positional = a.posonlyargs + a.args
    defaults = [False] * (len(positional) - len(a.defaults)) + [True] * len(a.defaults)
    out = [(p.arg, d) for p, d in zip(positional, defaults)]
    if a.vararg:
        out.append(("*" + a.vararg.arg, False))
    out += [(p.arg, d is not None) for p, d in zip(a.kwonlyargs, a.kw_defaults)]
    if a.kwarg:
        out.append(("**" + a.kwarg.arg, False))
    return [p for p in out if p[0] not in ("self", "cls")]


def _runtime_parameters(function):
    out = []
    for p in inspect.signature(function).parameters.values():
        if p.name in ("self", "cls"):
            continue
        prefix = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
        out.append((prefix + p.name, p.default is not p.empty))
    return out


def _stub_functions():
    """name -> stub node for module-level functions (the last of an @overload group stands for
    them all: overloads share one runtime signature) and Class.method for methods."""
    functions = {}
    for node in _stub_tree().body:
        if isinstance(node, ast.FunctionDef):
            functions[node.name] = node
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    functions[f"{node.name}.{item.name}"] = item
    return functions


def _stub_names():
    names = set()
    for node in _stub_tree().body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return names


def _public_module_names():
    """Functions and classes the package defines (not ones it imports) without a leading _."""
    return {name for name, value in vars(hrcsim).items()
            if not name.startswith("_") and (inspect.isfunction(value) or inspect.isclass(value))
            and getattr(value, "__module__", "").startswith("hrcsim")}


def test_every_public_name_is_exported_and_stubbed():
    exported = set(hrcsim.__all__)
    assert _public_module_names() <= exported, sorted(_public_module_names() - exported)
    assert exported <= _stub_names(), sorted(exported - _stub_names())
    for name in exported:
        assert hasattr(hrcsim, name), name


def _checked():
    functions = _stub_functions()
    cases = []
    for name, node in sorted(functions.items()):
        owner, _, attribute = name.rpartition(".")
        if attribute.startswith("__") or owner.startswith("_"):
            continue  # dunders follow their protocol; _StudentizedRange is checked below
        target = getattr(getattr(hrcsim, owner), attribute) if owner else getattr(hrcsim, attribute)
        if isinstance(target, property):
            continue
        cases.append(pytest.param(target, node, id=name))
    return cases


@pytest.mark.parametrize("function, node", _checked())
def test_the_stub_has_the_runtime_signature(function, node):
    assert _stub_parameters(node) == _runtime_parameters(function)


def test_the_studentized_range_methods_match_the_stub():
    functions = _stub_functions()
    for method in ("cdf", "sf", "ppf"):
        stub = [name for name, _ in _stub_parameters(functions[f"_StudentizedRange.{method}"])]
        assert stub == ["q" if method != "ppf" else "p", "k", "df"]
        runtime = getattr(hrcsim.srange, method)
        try:
            parameters = [p for p in inspect.signature(runtime).parameters if p not in ("self", "cls")]
        except (TypeError, ValueError):  # a compiled function without a signature
            pytest.skip(f"srange.{method} has no introspectable signature")
        assert parameters == stub, method


def test_the_check_fails_on_a_drifted_stub():
    """The comparison notices a missing, an extra and a reordered parameter."""
    def f(a, b=1, *, c=2):
        pass
    same = ast.parse("def f(a, b=..., *, c=...): ...").body[0]
    assert _stub_parameters(same) == _runtime_parameters(f)
    for drifted in ("def f(a, b=...): ...", "def f(a, b=..., *, c=..., d=...): ...",
                    "def f(b=..., a=..., *, c=...): ...", "def f(a, b, *, c=...): ..."):
        assert _stub_parameters(ast.parse(drifted).body[0]) != _runtime_parameters(f), drifted
