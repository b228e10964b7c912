"""The installed package: what it exports, its type stubs and docstrings."""

import inspect
import pathlib

import numpy as np

import flatquad


def test_exports_the_documented_api():
    for name in ["load_scenario", "plan", "track", "Controller", "Trajectory", "Plan", "Track",
                 "Scenario", "ScenarioError", "Error"]:
        assert hasattr(flatquad, name), name
    assert issubclass(flatquad.ScenarioError, flatquad.Error)
    assert issubclass(flatquad.Error, ValueError)


def public_members(cls):
    return {n for n in vars(cls) if not n.startswith("_")}


def test_ships_type_stubs_that_match_the_module_and_docstrings():
    import ast
    package = pathlib.Path(flatquad.__file__).parent
    assert (package / "py.typed").is_file()
    tree = ast.parse((package / "_flatquad.pyi").read_text())
    stub_classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    stub_functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert set(stub_classes) | stub_functions == set(flatquad.__all__)
    for name, node in stub_classes.items():
        cls = getattr(flatquad, name)
        assert inspect.getdoc(cls), name
        stubbed = {n.name for n in node.body if isinstance(n, ast.FunctionDef)
                   and not n.name.startswith("_")}
        stubbed |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        if issubclass(cls, Exception):
            continue  # attributes set per instance
        assert stubbed == public_members(cls), name
        for member in public_members(cls):
            assert inspect.getdoc(getattr(cls, member)), f"{name}.{member}"
    for name in stub_functions:
        assert inspect.getdoc(getattr(flatquad, name)), name


def test_sample_arrays_are_numpy_float64(root):
    s = flatquad.load_scenario(root / "scenarios" / "paper-sim1.yaml")
    p = flatquad.plan(s)
    d = p.sample()
    assert all(isinstance(v, np.ndarray) and v.dtype == np.float64 for v in d.values())
