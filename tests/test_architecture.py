"""The package's shape (architecture.md §2.6, issue #12): imports point down the layers, I/O and
printing stay at the edges, one definition of the boots, library errors name parameters (not
flags), and every command module has the same thin shape with help on every argument."""

import argparse
import ast
import importlib
import re
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "shearer_doe"
LAYER0 = {"errors", "_stats", "_options", "_summary", "_version", "_schemas"}

# module prefix -> shearer_doe subpackages it may import (None: anything); the layers of
# docs/architecture.md, bottom up
ALLOWED = {
    "errors": set(),
    "_version": set(),  # layer 0: the one __version__
    "_schemas": set(),  # layer 0: the schema number of every JSON document
    "_stats": set(),  # layer 0: numpy only
    "i18n": {"errors"},  # layer 0: the zh/en message catalogue
    "provenance": {"_version"},  # layer 0: hashes the model's sources without importing them
    "cluster": {"errors", "provenance"},  # Dask; imported only with a scheduler
    "_options": set(),
    "_summary": set(),  # layer 0: pandas only (how results render)
    "design": {"errors", "_summary", "_options", "i18n", "design"},
    "signals": {"errors", "_stats", "_summary", "_schemas", "signals"},
    "dynamics": {"errors", "_stats", "_options", "dynamics"},
    # the zh/en words of the textbook tables (直观分析表, 二元表) the analysis lays out
    "analysis": LAYER0 | {"i18n", "design", "signals", "analysis"},
    "io": LAYER0 | {"i18n", "design", "signals", "dynamics", "analysis", "io"},
    "plotting": {"errors", "i18n", "design", "signals", "analysis", "plotting"},
    "pipeline": LAYER0
    | {"i18n", "design", "signals", "dynamics", "analysis", "io", "provenance", "cluster"}
    | {"pipeline"},
    # the analysis pages, the experiment report's inputs and its rendering
    "report": LAYER0
    | {"i18n", "design", "signals", "analysis", "io", "plotting", "pipeline", "report"},
    # all in one; the zh/en title of the simulated experiment's analysis pages
    "run": LAYER0 | {"i18n", "design", "signals", "analysis", "io", "pipeline", "report"},
    # the local web page (shearer-doe ui): the library's functions laid out by Streamlit
    "ui": LAYER0
    | {"i18n", "design", "signals", "analysis", "io", "plotting", "pipeline", "report", "ui"},
    "cli": LAYER0
    | {"cli", "i18n", "design", "signals", "analysis", "io", "pipeline", "report", "run", "ui"},
    "__main__": {"cli"},
    "__init__": None,  # the public names, imported lazily (and for type checkers)
}
PURE = ("design", "signals", "dynamics", "analysis")
COMMAND_MODULES = sorted(p.stem for p in (PKG / "cli").glob("*.py") if not p.stem.startswith("_"))


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        yield path.relative_to(PKG).with_suffix("").parts[0], path


def _imports(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


def test_imports_point_down():
    for layer, path in _modules():
        assert layer in ALLOWED, f"{path}: add its layer to ALLOWED"
        allowed = ALLOWED[layer]
        if allowed is None:
            continue
        for name in _imports(ast.parse(path.read_text())):
            if name.startswith("shearer_doe."):
                target = name.split(".")[1]
                assert target in allowed, f"{path} imports {name}"


DOC = PKG.parent / "docs" / "architecture.md"
_ROW = re.compile(r"^\|\s*(\d+|—)\s*\|\s*`([\w_]+)`\s*\|(.*?)\|")


def _doc_layers() -> dict[str, set[str] | None]:
    """The layer table of docs/architecture.md: package -> what it may import (None: any)."""
    out: dict[str, set[str] | None] = {}
    for line in DOC.read_text(encoding="utf-8").splitlines():
        m = _ROW.match(line)
        if not m:
            continue
        cell = m.group(3)
        if "anything" in cell:
            out[m.group(2)] = None
            continue
        names = set(re.findall(r"`([\w_]+)`", cell))
        if "layer 0" in cell:
            names |= LAYER0
        out[m.group(2)] = names
    return out


def test_the_architecture_page_states_the_layers_the_code_keeps():
    """docs/architecture.md's layer table is the ALLOWED table: a new package, or an import
    edge added to one side only, fails here (the page is kept true, not just written once)."""
    doc = _doc_layers()
    assert set(doc) == set(ALLOWED), set(doc) ^ set(ALLOWED)
    for name, allowed in ALLOWED.items():
        assert doc[name] == allowed, (name, doc[name], allowed)
    top = {p.stem for p in PKG.iterdir() if p.suffix == ".py" or (p / "__init__.py").exists()}
    assert top - {"py"} <= set(ALLOWED), top - set(ALLOWED)


def test_the_layering_test_sees_a_violation(tmp_path):
    """The check above can fail: a pure module importing io is caught."""
    tree = ast.parse("from shearer_doe.io.tables import write_csv\n")
    assert [n.split(".")[1] for n in _imports(tree)] == ["io"]
    assert "io" not in ALLOWED["analysis"]


def test_pure_layers_do_no_io_and_no_plotting():
    banned = {"matplotlib", "tomllib", "h5py", "openpyxl"}
    for layer, path in _modules():
        if layer not in PURE:
            continue
        tree = ast.parse(path.read_text())
        roots = {n.split(".")[0] for n in _imports(tree)}
        assert not roots & banned, f"{path} imports {roots & banned}"
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
                assert node.func.id not in {"open", "print"}, f"{path}: {node.func.id}()"


def _assigned_names(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign):
            yield from (t.id for t in node.targets if isinstance(t, ast.Name))


def test_the_boots_are_defined_once():
    """``BOOTS`` lives in ``_options``; ``dynamics/layout.py`` still has its copy until the
    model work on main imports the shared one (issue #12's closing note), so it must agree."""
    from shearer_doe._options import BOOTS
    from shearer_doe.dynamics.layout import BOOTS as MODEL_BOOTS

    where = [
        path.relative_to(PKG).as_posix()
        for _, path in _modules()
        if "BOOTS" in set(_assigned_names(ast.parse(path.read_text())))
    ]
    assert sorted(where) == ["_options.py", "dynamics/layout.py"]
    assert MODEL_BOOTS == BOOTS


_FLAG = re.compile(r"(?<![\w-])--[a-z][a-z-]+")


def _raised_strings(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and node.exc is not None:
            for sub in ast.walk(node.exc):
                if isinstance(sub, ast.Constant) and isinstance(sub.value, str):
                    yield sub.lineno, sub.value


def test_library_errors_name_parameters_not_flags():
    """Only the CLI knows its flags; it rewrites `param` into --param (cli._common.with_flags)."""
    for layer, path in _modules():
        if layer == "cli":
            continue
        for line, text in _raised_strings(ast.parse(path.read_text())):
            assert not _FLAG.search(text), f"{path}:{line}: {text!r} names a flag"


@pytest.mark.parametrize("name", COMMAND_MODULES)
def test_every_command_module_has_the_thin_shape(name):
    module = importlib.import_module(f"shearer_doe.cli.{name}")
    assert module.HELP and module.DESCRIPTION
    assert callable(module.add_arguments) and callable(module.run)
    run_src = ast.get_source_segment(
        Path(module.__file__).read_text(),
        next(
            n
            for n in ast.parse(Path(module.__file__).read_text()).body
            if isinstance(n, ast.FunctionDef) and n.name == "run"
        ),
    )
    assert run_src.count("\n") <= 40, f"{name}.run is {run_src.count(chr(10))} lines"


def test_every_command_and_argument_has_help_and_no_stray_percent():
    from shearer_doe.cli import COMMANDS, build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert set(sub.choices) == set(COMMANDS)
    for name, p in sub.choices.items():
        for action in p._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help, f"{name}: {action.dest} has no help text"
        text = p.format_help()
        assert "%%" not in text, f"{name} --help prints '%%'"
        for opt in ("-o", "--json"):
            actions = [a for a in p._actions if opt in a.option_strings]
            if actions and opt == "-o":
                assert actions[0].metavar == "DIR", name
            if actions and opt == "--json":
                assert actions[0].metavar == "PATH" and actions[0].const == "-", name
