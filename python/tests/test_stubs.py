"""The type stubs (manikin/_manikin.pyi, manikin/__init__.pyi) match the module: every name
and every parameter of a bound function is in them, and nothing else."""

import ast
import pathlib
import re

import manikin
from manikin import _manikin

PKG = pathlib.Path(manikin.__file__).parent


def stub(name):
    return ast.parse((PKG / name).read_text())


def params(node):
    a = node.args
    return [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg != "self"]


def doc_params(obj):
    """Parameter names from pybind11's signature line(s): 'f(a: int, b: str = ...) -> T'."""
    doc = (obj.__doc__ or "").strip().splitlines()
    line = doc[0] if doc else ""
    m = re.match(r"^\w+\((.*)\)\s*->", line)
    if not m:
        return None
    names = []
    depth, cur = 0, ""
    for ch in m.group(1):
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            names.append(cur)
            cur = ""
        else:
            cur += ch
    if cur.strip():
        names.append(cur)
    names = [n.split(":")[0].strip() for n in names]
    return [n for n in names if n and n != "self"]


def test_every_module_name_is_stubbed_and_no_more():
    tree = stub("_manikin.pyi")
    stubbed = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stubbed[node.name] = node
        elif isinstance(node, ast.AnnAssign):
            stubbed[node.target.id] = node
    public = {n for n in dir(_manikin) if not n.startswith("_")} | {"__version__"}
    assert public == set(stubbed), public ^ set(stubbed)
    for name, node in stubbed.items():
        obj = getattr(_manikin, name)
        if isinstance(node, ast.FunctionDef):
            assert params(node) == doc_params(obj), name
        if isinstance(node, ast.ClassDef) and name != "InputError":
            members = {}
            for m in node.body:  # a property's setter comes after its getter: keep the getter
                if isinstance(m, ast.FunctionDef):
                    members.setdefault(m.name, m)
            members.update({m.target.id: m for m in node.body if isinstance(m, ast.AnnAssign)})
            real = {n for n in dir(obj) if not n.startswith("_")}
            real |= {n for n in members if n.startswith("__") and n in vars(obj)}  # __init__, __len__
            assert set(members) == real, (name, set(members) ^ real)
            for mname, m in members.items():
                accessor = any((isinstance(d, ast.Name) and d.id == "property") or
                               (isinstance(d, ast.Attribute) and d.attr == "setter") for d in m.decorator_list)
                if isinstance(m, ast.FunctionDef) and not mname.startswith("__") and not accessor:
                    assert params(m) == doc_params(getattr(obj, mname)), f"{name}.{mname}"


def test_the_package_stub_covers_the_helpers():
    tree = stub("__init__.pyi")
    names = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert {"GuideAdvisor", "population", "frame_positions"} <= names
    for n in names:
        assert hasattr(manikin, n), n
    assert (PKG / "py.typed").exists()
