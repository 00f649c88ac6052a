"""numpydoc validation of the public functions, classes and methods (issue 13 item 5).

numpydoc's own validator (``numpydoc.validate``, pinned in requirements.txt) runs over every
public object of the modules in ``CHECKED``: the module-level functions and classes (names in
``__all__`` when the module has one, otherwise every name without a leading underscore defined
in the module; numba kernels are checked through their Python function) and the public methods
of those classes (names without a leading underscore defined in the class itself: plain,
static and class methods; properties and inherited methods are not checked there). A class's
``__init__`` parameters are documented in the class docstring, as numpydoc does. The checks are
the ones about content, i.e. what a caller needs to know:

- GL08 the object has no docstring;
- SS01 no summary;
- PR01 a parameter is not documented; PR02 a documented parameter does not exist;
- RT01 a function that returns a value has no Returns section.

numpydoc's style checks (summary verb mood SS05, full stops PR09/RT05, capitals, Examples EX01,
See Also SA01, extended summary ES01) are not enforced: they add no content.

``CHECKED`` must name every module of the project's packages that has a public function,
class or method (`test_every_module_with_public_callables_is_checked` finds them by walking the
packages), except the modules in ``PENDING``, each with its reason; a pending module must still
fail the check (`test_pending_modules_are_still_pending`), so the list only shrinks. Modules
without public functions or classes (``constants``, ``requirement``, ``schemas``, the
``*.parameters`` tables of sat_controller and sat_sensors, ``wheel_parameters``) have nothing
to check.
"""
import importlib
import inspect
import pkgutil

import pytest
from numpydoc.docscrape import get_doc_object
from numpydoc.validate import validate

PACKAGES = ("sat_common", "sat_dynamics", "sat_sensors", "sat_controller", "sat_sim",
            "sat_campaign", "stereo_planner")
CHECKED = (
    "sat_campaign.batch",
    "sat_campaign.budget",
    "sat_campaign.cli",
    "sat_campaign.distributed",
    "sat_campaign.factors",
    "sat_campaign.indices",
    "sat_campaign.models",
    "sat_campaign.montecarlo",
    "sat_campaign.paper",
    "sat_campaign.pitch_model",
    "sat_campaign.plots",
    "sat_campaign.report",
    "sat_campaign.requirement",
    "sat_campaign.sensitivity",
    "sat_campaign.statistics",
    "sat_campaign.threeaxis",
    "sat_common.cdr",
    "sat_common.codecs",
    "sat_common.html_report",
    "sat_common.interface",
    "sat_common.node_support",
    "sat_common.parameters",
    "sat_common.random_streams",
    "sat_common.records",
    "sat_common.shared_parameters",
    "sat_common.simtime",
    "sat_controller.attitude_controller",
    "sat_controller.bdot",
    "sat_controller.controller_node",
    "sat_controller.disturbance_model",
    "sat_controller.factory",
    "sat_controller.floquet",
    "sat_controller.lqr_design",
    "sat_controller.magnetic_laws",
    "sat_controller.momentum_bias",
    "sat_controller.onboard",
    "sat_controller.protocol",
    "sat_controller.riccati_kernel",
    "sat_controller.wheel_control",
    "sat_dynamics.analytic_models",
    "sat_dynamics.atmosphere",
    "sat_dynamics.attitude",
    "sat_dynamics.dynamics_node",
    "sat_dynamics.environment",
    "sat_dynamics.environment_node",
    "sat_dynamics.facets",
    "sat_dynamics.geometry",
    "sat_dynamics.geomagnetic",
    "sat_dynamics.kernels",
    "sat_dynamics.orbits",
    "sat_dynamics.parameters",
    "sat_dynamics.plant",
    "sat_dynamics.real_world",
    "sat_dynamics.rigid_body",
    "sat_dynamics.sun",
    "sat_dynamics.timescales",
    "sat_dynamics.trajectory",
    "sat_dynamics.wheels",
    "sat_sensors.models",
    "sat_sensors.sensors_node",
    "sat_sim.analysis",
    "sat_sim.bag",
    "sat_sim.bag_append",
    "sat_sim.bag_qos",
    "sat_sim.cdr",
    "sat_sim.compiled_driver",
    "sat_sim.domain",
    "sat_sim.driver",
    "sat_sim.foxglove_bridge_node",
    "sat_sim.launcher",
    "sat_sim.live_view",
    "sat_sim.progress",
    "sat_sim.recorder_node",
    "sat_sim.recover",
    "sat_sim.replay",
    "sat_sim.run_report",
    "sat_sim.run_files",
    "sat_sim.scenario",
    "sat_sim.shm",
    "sat_sim.soak",
    "sat_sim.stereo_analysis",
    "sat_sim.stereo_program",
    "sat_sim.tick_chain",
    "sat_sim.viewer",
    "sat_sim.viewer_stream",
    "stereo_planner.attitude",
    "stereo_planner.errors",
    "stereo_planner.geometry",
    "stereo_planner.maps",
    "stereo_planner.messages",
    "stereo_planner.parameters",
    "stereo_planner.planner",
    "stereo_planner.planner_node",
    "stereo_planner.plots",
    "stereo_planner.products",
    "stereo_planner.report",
    "stereo_planner.retarget",
    "stereo_planner.verification",
    "stereo_planner.access",
    "stereo_planner.ellipsoid",
    "stereo_planner.ephemeris",
    "stereo_planner.footprints",
    "stereo_planner.real_planner",
    "stereo_planner.real_target",
    "stereo_planner.real_verification",
    "stereo_planner.schedule",
    "stereo_planner.tri_stereo",
    "stereo_planner.targets",
)
# module -> why it is not checked yet (the goal, reached, is none; a module added here needs its
# reason and must still fail the check)
PENDING = {}

CODES = ("GL08", "SS01", "PR01", "PR02", "RT01")


def _python_function(obj):
    """The plain function behind a numba dispatcher (or the object itself)."""
    return getattr(obj, "py_func", obj)


def _methods(cls):
    """(name, function) of the public methods defined in `cls` itself (not its bases)."""
    out = []
    for name, attr in vars(cls).items():
        if name.startswith("_") or isinstance(attr, property):
            continue
        fn = _python_function(attr.__func__ if isinstance(attr, (staticmethod, classmethod)) else attr)
        if inspect.isfunction(fn):
            out.append((name, getattr(cls, name)))
    return out


def public_functions(module_name):
    """(qualified name, object) of the public functions, classes and methods of a module."""
    mod = importlib.import_module(module_name)
    names = getattr(mod, "__all__", None) or [n for n in vars(mod) if not n.startswith("_")]
    out = []
    for name in names:
        obj = getattr(mod, name)
        fn = _python_function(obj)
        if inspect.isfunction(fn) and fn.__module__ == module_name:
            out.append((f"{module_name}.{name}", fn))
        elif inspect.isclass(obj) and obj.__module__ == module_name:
            out.append((f"{module_name}.{name}", obj))
            out.extend((f"{module_name}.{name}.{m}", meth) for m, meth in _methods(obj))
    return out


def project_modules():
    """Every module of the project's packages (the names, imported)."""
    out = []
    for pkg in PACKAGES:
        for info in pkgutil.iter_modules(importlib.import_module(pkg).__path__):
            out.append(f"{pkg}.{info.name}")
    return sorted(out)


def content_errors(fn):
    """The numpydoc errors of `fn` among CODES, as 'CODE message' strings."""
    # the doc object of the plain Python function (a numba dispatcher hides its source)
    result = validate(get_doc_object(fn))
    return [f"{code} {msg}" for code, msg in result["errors"] if code in CODES]


def module_errors(module_name):
    """{qualified name: errors} of the public objects of a module that fail the checks."""
    return {name: errs for name, fn in public_functions(module_name) if (errs := content_errors(fn))}


@pytest.mark.parametrize("module_name", CHECKED)
def test_public_functions_have_numpydoc_parameters_and_returns(module_name):
    assert module_name not in PENDING, f"{module_name} is both checked and pending"
    assert public_functions(module_name), f"{module_name}: no public functions found (wrong module list?)"
    bad = module_errors(module_name)
    assert not bad, "numpydoc: " + "; ".join(f"{n}: {', '.join(e)}" for n, e in sorted(bad.items()))


def test_every_module_with_public_callables_is_checked():
    missing = [m for m in project_modules()
               if public_functions(m) and m not in CHECKED and m not in PENDING]
    assert not missing, f"modules neither in CHECKED nor in PENDING: {missing}"


def test_pending_modules_are_still_pending():
    """A pending module that passes belongs in CHECKED (the exclusions only shrink). One test over
    the whole dict (not parametrized: an empty PENDING would be a skipped test)."""
    no_reason = [m for m in sorted(PENDING) if not PENDING[m]]
    passing = [m for m in sorted(PENDING) if not module_errors(m)]
    assert not no_reason, f"pending without a reason: {no_reason}"
    assert not passing, f"pending modules that pass (move them to CHECKED): {passing}"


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


class _Documented:
    """A class with its ``__init__`` parameter documented.

    Parameters
    ----------
    n : int
        Count.
    """

    def __init__(self, n):
        self.n = n

    def twice(self):
        """Twice the count.

        Returns
        -------
        int
            2 n.
        """
        return 2 * self.n

    def undocumented(self, k):
        return k * self.n


class _Undocumented:
    def __init__(self, n):
        self.n = n


def test_the_validator_reports_what_is_missing():
    """The check can fail: hand-written functions with known defects give the expected codes."""
    assert [e[:4] for e in content_errors(_undocumented)] == ["GL08"]
    assert content_errors(_documented) == []
    assert sorted(e[:4] for e in content_errors(_wrong_parameter)) == ["PR01", "PR02", "RT01"]
    # classes and their own public methods
    assert [name for name, _ in _methods(_Documented)] == ["twice", "undocumented"]
    assert content_errors(_Documented) == [] and content_errors(_Documented.twice) == []
    assert [e[:4] for e in content_errors(_Documented.undocumented)] == ["GL08"]
    assert [e[:4] for e in content_errors(_Undocumented)] == ["GL08"]
