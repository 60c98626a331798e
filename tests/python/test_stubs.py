"""The package's type stubs name every public name of the module with plan's real defaults, and
every public name has a docstring."""
import ast
import inspect
import pathlib

import omniplan

PACKAGE = pathlib.Path(omniplan.__file__).parent
STUBS = ast.parse((PACKAGE / "__init__.pyi").read_text())


def stub_definitions():
    """Top-level names of the stubs → their node."""
    out = {}
    for node in STUBS.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            out[node.name] = node
        elif isinstance(node, ast.AnnAssign):
            out[node.target.id] = node
        elif isinstance(node, ast.Assign):
            out[node.targets[0].id] = node
    return out


def class_members(node):
    names = set()
    for item in node.body:
        if isinstance(item, ast.FunctionDef):
            names.add(item.name)
        elif isinstance(item, ast.AnnAssign):
            names.add(item.target.id)
    return {n for n in names if not n.startswith("_")}


def public_members(cls):
    return {n for n in vars(cls) if not n.startswith("_")}


def test_typed_package_files_beside_the_module():
    assert (PACKAGE / "py.typed").is_file()
    assert list(PACKAGE.glob("_omniplan.cpython-*.so"))


def test_stubs_name_every_public_name():
    stubs = stub_definitions()
    missing = [n for n in omniplan.__all__ if n not in stubs]
    assert not missing
    assert "__version__" in stubs


def test_stub_classes_have_every_member():
    stubs = stub_definitions()
    for name in omniplan.__all__:
        value = getattr(omniplan, name)
        if inspect.isclass(value) and not issubclass(value, Exception):
            assert class_members(stubs[name]) == public_members(value), name


def test_stub_plan_defaults_are_plan_options():
    node = stub_definitions()["plan"]
    args = node.args
    stub = {a.arg: ast.literal_eval(d) for a, d in zip(args.kwonlyargs, args.kw_defaults)}
    assert stub == omniplan._omniplan._plan_defaults()


def test_every_public_name_has_a_docstring():
    undocumented = []
    for name in omniplan.__all__:
        value = getattr(omniplan, name)
        if not (value.__doc__ or "").strip():
            undocumented.append(name)
        if inspect.isclass(value) and not issubclass(value, Exception):
            for member in public_members(value):
                if not (getattr(value, member).__doc__ or "").strip():
                    undocumented.append(name + "." + member)
    assert not undocumented
