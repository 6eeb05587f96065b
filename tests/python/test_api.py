"""The package exports its API and nothing else: every name in `__all__` of skein and of its
public submodules exists and is documented in docs/python.md, and no helper (a stdlib or numpy
module, `from __future__` flags) shows up among the public names of `dir()`."""

import re
import subprocess
import sys
import types

import pytest

import skein
import skein.gym
import skein.plot
import skein.scenarios
from conftest import REPO

# the public submodules (docs/python.md, "API"); every other module of the package is private
SUBMODULES = {"plot": skein.plot, "gym": skein.gym, "scenarios": skein.scenarios}


def documented_names():
    """Every identifier inside a `code span` of docs/python.md (skein.plot.main gives skein,
    plot, main); a span may run over a line break."""
    text = (REPO / "docs" / "python.md").read_text()
    spans = re.findall(r"`([^`]+)`", text)
    return {w for s in spans for w in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", s)}


def public(module):
    return sorted(n for n in dir(module) if not n.startswith("_"))


@pytest.mark.parametrize("module", [skein, *SUBMODULES.values()], ids=lambda m: m.__name__)
def test_every_exported_name_exists_and_is_documented(module):
    assert module.__all__, f"{module.__name__} has no __all__"
    assert len(set(module.__all__)) == len(module.__all__), "a name twice"
    docs = documented_names()
    for name in module.__all__:
        assert hasattr(module, name), f"{module.__name__}.{name}: in __all__ but missing"
        assert name in docs, f"{module.__name__}.{name}: exported but not in docs/python.md"


def test_no_helper_module_is_public():
    # skein: the public names are __all__ and the public submodules, nothing else
    extra = set(public(skein)) - set(skein.__all__) - set(SUBMODULES)
    assert not extra, f"skein exports helpers: {sorted(extra)}"
    for name in public(skein):
        if isinstance(getattr(skein, name), types.ModuleType):
            assert name in SUBMODULES, f"skein.{name}: a module, not the package's API"
    # the submodules: no module object among their public names (os, json, numpy as np, ...)
    for mod in SUBMODULES.values():
        mods = [n for n in public(mod) if isinstance(getattr(mod, n), types.ModuleType)]
        assert not mods, f"{mod.__name__} exports modules: {mods}"
        assert "annotations" not in public(mod), f"{mod.__name__}: from __future__ import shows"


def test_star_import_and_dir_of_a_fresh_interpreter():
    # in a new interpreter (nothing imported but skein): `from skein import *` gives __all__,
    # and dir(skein) lists FormationEnv although it is imported on first use, and the one
    # submodule `import skein` imports itself (skein.scenarios.path works without an import)
    code = ("import skein; names = sorted(n for n in dir(skein) if not n.startswith('_')); "
            "ns = {}; exec('from skein import *', ns); ns.pop('__builtins__'); "
            "print(sorted(ns) == sorted(skein.__all__), 'FormationEnv' in dir(skein), names)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    star, lazy, names = r.stdout.split(" ", 2)
    assert star == "True" and lazy == "True", r.stdout
    assert eval(names) == sorted(set(skein.__all__) - {"__version__"} | {"scenarios"}), r.stdout


def test_plot_entry_points_are_kept():
    # app/main.cc runs `skein.plot.main(sys.argv[1:], prog='skein plot')`; the tests and users
    # use PLOTS and DRAW, and PlotError is the one class every part raises
    assert callable(skein.plot.main) and callable(skein.plot.write_plots)
    assert set(skein.plot.DRAW) == set(skein.plot.PLOTS)
    from skein import _runlogs
    assert skein.plot.PlotError is _runlogs.PlotError
    assert issubclass(skein.plot.PlotError, ValueError)
