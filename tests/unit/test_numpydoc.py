"""numpydoc validation of the public functions of the core modules (issue 13 item 5).

numpydoc's own validator (``numpydoc.validate``, pinned in requirements.txt) runs over every
public module-level function of the modules in ``CHECKED`` (names in ``__all__`` when the module
has one, otherwise every name without a leading underscore defined in the module; numba kernels
are checked through their Python function). The checks are the ones about content, i.e. what a
caller needs to know:

- GL08 the object has no docstring;
- SS01 no summary;
- PR01 a parameter is not documented; PR02 a documented parameter does not exist;
- RT01 a function that returns a value has no Returns section.

numpydoc's style checks (summary verb mood SS05, full stops PR09/RT05, capitals, Examples EX01,
See Also SA01, extended summary ES01) are not enforced: they add no content.

Not covered yet:

- other work in progress moves or rewrites these files (issue 13 items 3-4), so their docstrings
  are left to that work: ``sat_dynamics.plant``, ``sat_dynamics.dynamics_node``,
  ``sat_dynamics.environment_node``, ``sat_sensors.sensors_node``,
  ``stereo_planner.planner_node``, ``sat_common.interface`` and the packages ``sat_controller``,
  ``sat_sim`` (but for its viewer modules ``sat_sim.viewer`` and ``sat_sim.cdr``) and
  ``sat_campaign``;
- ``sat_common.node_support`` (the node base): the stereo planner's node moves onto it and the
  message codecs move into ``sat_common`` (issue 13 item 4), so it is left to that work;
- class methods are not checked in any module yet; ``sat_sensors.parameters`` and the
  ``constants``/``errors`` modules have no functions.
"""
import importlib
import inspect

import pytest
from numpydoc.docscrape import get_doc_object
from numpydoc.validate import validate

CHECKED = (
    "sat_common.parameters",
    "sat_common.random_streams",
    "sat_common.simtime",
    "sat_dynamics.analytic_models",
    "sat_dynamics.atmosphere",
    "sat_dynamics.attitude",
    "sat_dynamics.environment",
    "sat_dynamics.facets",
    "sat_dynamics.geomagnetic",
    "sat_dynamics.kernels",
    "sat_dynamics.orbits",
    "sat_dynamics.parameters",
    "sat_dynamics.real_world",
    "sat_dynamics.rigid_body",
    "sat_dynamics.sun",
    "sat_dynamics.timescales",
    "sat_dynamics.trajectory",
    "sat_dynamics.wheels",
    "sat_sensors.models",
    "sat_sim.cdr",
    "sat_sim.viewer",
    "stereo_planner.attitude",
    "stereo_planner.geometry",
    "stereo_planner.maps",
    "stereo_planner.planner",
    "stereo_planner.plots",
    "stereo_planner.report",
    "stereo_planner.retarget",
    "stereo_planner.verification",
    "stereo_planner.access",
    "stereo_planner.ellipsoid",
    "stereo_planner.ephemeris",
    "stereo_planner.footprints",
    "stereo_planner.real_planner",
    "stereo_planner.real_verification",
    "stereo_planner.schedule",
)
CODES = ("GL08", "SS01", "PR01", "PR02", "RT01")


def _python_function(obj):
    """The plain function behind a numba dispatcher (or the object itself)."""
    return getattr(obj, "py_func", obj)


def public_functions(module_name):
    """(qualified name, function) of the public module-level functions of a module."""
    mod = importlib.import_module(module_name)
    names = getattr(mod, "__all__", None) or [n for n in vars(mod) if not n.startswith("_")]
    out = []
    for name in names:
        fn = _python_function(getattr(mod, name))
        if inspect.isfunction(fn) and fn.__module__ == module_name:
            out.append((f"{module_name}.{name}", fn))
    return out


def content_errors(fn):
    """The numpydoc errors of `fn` among CODES, as 'CODE message' strings."""
    # the doc object of the plain Python function (a numba dispatcher hides its source)
    result = validate(get_doc_object(fn))
    return [f"{code} {msg}" for code, msg in result["errors"] if code in CODES]


@pytest.mark.parametrize("module_name", CHECKED)
def test_public_functions_have_numpydoc_parameters_and_returns(module_name):
    functions = public_functions(module_name)
    assert functions, f"{module_name}: no public functions found (wrong module list?)"
    bad = {name: errs for name, fn in functions if (errs := content_errors(fn))}
    assert not bad, "numpydoc: " + "; ".join(f"{n}: {', '.join(e)}" for n, e in sorted(bad.items()))


def _undocumented(a, b):
    return a + b


def _documented(a, b):
    """Sum of two numbers.

    Parameters
    ----------
    a, b : float
        Terms [m].

    Returns
    -------
    float
        a + b [m].
    """
    return a + b


def _wrong_parameter(a):
    """Twice a.

    Parameters
    ----------
    x : float
        Not a parameter of the function.
    """
    return 2 * a


def test_the_validator_reports_what_is_missing():
    """The check can fail: hand-written functions with known defects give the expected codes."""
    assert [e[:4] for e in content_errors(_undocumented)] == ["GL08"]
    assert content_errors(_documented) == []
    assert sorted(e[:4] for e in content_errors(_wrong_parameter)) == ["PR01", "PR02", "RT01"]
