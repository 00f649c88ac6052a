"""Parameter schemas, scenario files and their validation (no rclpy).

Every node declares its parameters from one `ParameterSchema` (the single source of truth for
names, types, defaults, units and checks). The launcher validates a scenario against the same
schemas before it starts any process, so a bad value stops the run at start-up with one line
naming the parameter. Scenario files use the ROS 2 `ros__parameters` layout:

    /**:                 # shared by every node (seed, orbit, epoch, ...)
      ros__parameters: {...}
    dynamics:            # one section per node name
      ros__parameters: {...}
"""
from dataclasses import dataclass, field
import math
import re

import yaml


class _Loader(yaml.SafeLoader):
    """SafeLoader that reads floats as YAML 1.2 (and the ROS parameter parser) do: '1e7' and
    '3.986004418e14' are doubles, not strings."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))
# ... and, as the ROS parameter parser, an unquoted date-time is a string (epoch_utc), not a
# datetime object
_Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:timestamp"]
    for k, v in _Loader.yaml_implicit_resolvers.items()}


class ParameterError(ValueError):
    """A parameter or scenario is invalid; str() is a one-line message naming it."""


_TYPES = {bool: "bool", int: "int", float: "double", str: "string"}


@dataclass(frozen=True)
class Param:
    """One parameter of a node's schema.

    Parameters
    ----------
    name : str
        Dotted name (``orbit.altitude_km``), as in the YAML ros__parameters.
    default : bool, int, float, str or list
        Default value; its type is the parameter's type (`type_name`).
    description : str, optional
        What the parameter sets.
    unit : str, optional
        Unit of the value ("km", "deg", "s", ...), empty when dimensionless.
    check : callable, optional
        check(value) -> error text ("must ...") or None when valid; None: no check.
    choices : tuple, optional
        The admissible values (empty: any value of the type).
    """

    name: str
    default: object
    description: str = ""
    unit: str = ""
    check: object = None
    choices: tuple = ()

    @property
    def type_name(self):
        d = self.default
        if isinstance(d, (list, tuple)):
            inner = type(d[0]) if d else float
            return _TYPES[inner] + "[]"
        return _TYPES[type(d)]

    def coerce(self, value):
        """Convert a value to this parameter's type and check it.

        Parameters
        ----------
        value : object
            The value as given (YAML, command line, ROS parameter).

        Returns
        -------
        bool, int, float, str or list
            The value in the parameter's type (int -> float for a double, tuples -> lists).

        Raises
        ------
        ParameterError
            Wrong type, not finite, outside the 64-bit range, not one of `choices`, or failing
            `check`; the message names the parameter.
        """
        t = self.type_name
        try:
            if t == "bool":
                if not isinstance(value, bool):
                    raise TypeError
                out = value
            elif t == "int":
                if isinstance(value, bool) or not isinstance(value, int):
                    raise TypeError
                out = int(value)
            elif t == "double":
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise TypeError
                out = float(value)
            elif t == "string":
                if not isinstance(value, str):
                    raise TypeError
                out = value
            elif t == "double[]":
                if not isinstance(value, (list, tuple)) or any(
                        isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
                    raise TypeError
                out = [float(v) for v in value]
            elif t == "string[]":
                if not isinstance(value, (list, tuple)) or any(not isinstance(v, str) for v in value):
                    raise TypeError
                out = list(value)
            else:  # pragma: no cover - schema error
                raise TypeError
        except TypeError:
            raise ParameterError(f"parameter '{self.name}': expected {t}, got {value!r}") from None
        if t == "int" and not -2 ** 63 <= out < 2 ** 63:
            raise ParameterError(f"parameter '{self.name}': must fit a 64-bit integer (a ROS int64 "
                                 f"parameter), got {value!r}")
        if t in ("double", "double[]"):
            vals = out if isinstance(out, list) else [out]
            if any(not math.isfinite(v) for v in vals):
                raise ParameterError(f"parameter '{self.name}': must be finite, got {value!r}")
        if self.choices and out not in self.choices:
            raise ParameterError(
                f"parameter '{self.name}': {out!r} is not one of {', '.join(map(str, self.choices))}")
        if self.check is not None:
            msg = self.check(out)
            if msg:
                raise ParameterError(f"parameter '{self.name}': {msg} (got {value!r})")
        return out


# --- reusable checks -----------------------------------------------------------------------
def positive(v):
    """Check of a parameter value: > 0.

    Parameters
    ----------
    v : float
        The parameter's value.

    Returns
    -------
    str or None
        The error text ("must ..."), or None when the value is valid.
    """
    return None if v > 0 else "must be > 0"


def non_negative(v):
    """Check of a parameter value: >= 0.

    Parameters
    ----------
    v : float
        The parameter's value.

    Returns
    -------
    str or None
        The error text ("must ..."), or None when the value is valid.
    """
    return None if v >= 0 else "must be >= 0"


def length(n):
    """Check of a list parameter: exactly `n` elements.

    Parameters
    ----------
    n : int
        Required number of elements.

    Returns
    -------
    callable (value) -> str or None
        The check: an error text, or None when the value is valid.
    """
    def check(v):
        return None if len(v) == n else f"must have {n} elements"
    return check


def all_of(*checks):
    """Check that applies several checks in order and reports the first error.

    Parameters
    ----------
    *checks : callable
        Checks (value) -> str or None.

    Returns
    -------
    callable (value) -> str or None
        The check: an error text, or None when the value is valid.
    """
    def check(v):
        for c in checks:
            msg = c(v)
            if msg:
                return msg
        return None
    return check


def each_positive(v):
    """Check of a list parameter: every element > 0.

    Parameters
    ----------
    v : sequence of float
        The parameter's value.

    Returns
    -------
    str or None
        The error text ("must ..."), or None when the value is valid.
    """
    return None if all(x > 0 for x in v) else "every element must be > 0"


@dataclass
class ParameterSchema:
    """The parameters of one node (or of a shared group), by name.

    Parameters
    ----------
    node : str
        Name of the node (or group), used in the error messages.
    params : list of Param
        The parameters; names must be unique.
    """

    node: str
    params: list = field(default_factory=list)

    def __post_init__(self):
        self._by_name = {p.name: p for p in self.params}
        if len(self._by_name) != len(self.params):
            raise ValueError(f"duplicate parameter in schema {self.node}")

    def __contains__(self, name):
        return name in self._by_name

    def __getitem__(self, name):
        return self._by_name[name]

    def names(self):
        """Names of the parameters, in declaration order.

        Returns
        -------
        list of str
            The dotted names.
        """
        return list(self._by_name)

    def defaults(self):
        """Default value of every parameter.

        Returns
        -------
        dict
            {name: default}.
        """
        return {p.name: p.default for p in self.params}

    def resolve(self, overrides, strict=True):
        """Defaults updated with validated overrides.

        Parameters
        ----------
        overrides : Mapping[str, object]
            {name: value} to apply, each coerced by its `Param.coerce`.
        strict : bool, optional
            True: an unknown name raises ParameterError; False: it is ignored.

        Returns
        -------
        dict
            {name: value} of every parameter of the schema.
        """
        out = self.defaults()
        for name, value in overrides.items():
            if name not in self._by_name:
                if strict:
                    raise ParameterError(f"unknown parameter '{name}' for node '{self.node}'")
                continue
            out[name] = self._by_name[name].coerce(value)
        return out

    def merged(self, *others):
        """This schema with the parameters of other schemas appended (first definition wins).

        Parameters
        ----------
        *others : ParameterSchema
            Schemas whose parameters not already named here are added, in order.

        Returns
        -------
        ParameterSchema
            A new schema under this schema's node name.
        """
        params = list(self.params)
        seen = set(self._by_name)
        for o in others:
            for p in o.params:
                if p.name not in seen:
                    params.append(p)
                    seen.add(p.name)
        return ParameterSchema(self.node, params)


def flatten(tree, prefix=""):
    """Flatten nested dicts into dotted names, as ROS 2 does for ros__parameters.

    Parameters
    ----------
    tree : dict
        Nested parameter dict.
    prefix : str, optional
        Name prefix of `tree`'s keys.

    Returns
    -------
    dict
        {dotted name: value}.
    """
    out = {}
    for k, v in tree.items():
        name = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, dict):
            out.update(flatten(v, name))
        else:
            out[name] = v
    return out


def load_parameter_file(path):
    """Read a ros__parameters YAML file.

    Parameters
    ----------
    path : str or os.PathLike
        The YAML file.

    Returns
    -------
    dict
        {section: {dotted name: value}}; a one-line ParameterError for an unreadable or malformed
        file.
    """
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.load(f, Loader=_Loader)
    except OSError as e:
        raise ParameterError(f"cannot read parameter file {path}: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise ParameterError(f"{path} is not a UTF-8 text file (byte 0x{e.object[e.start]:02x} at "
                             f"offset {e.start})") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        what = " ".join(str(getattr(e, "problem", None) or e).split())   # one line
        raise ParameterError(f"malformed YAML in {path}{where}: {what}") from None
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise ParameterError(f"{path}: top level must be a mapping of node names")
    out = {}
    for section, body in doc.items():
        if not isinstance(body, dict) or set(body) != {"ros__parameters"} or not isinstance(
                body["ros__parameters"], dict):
            raise ParameterError(f"{path}: section '{section}' must contain only a 'ros__parameters' mapping")
        out[str(section)] = flatten(body["ros__parameters"])
    return out


def parse_set_option(text):
    """Parse a --set option 'name=value' (value in YAML syntax).

    Parameters
    ----------
    text : str
        The option's argument.

    Returns
    -------
    name : str
        Parameter name.
    value : object
        Its value as YAML parses it; a one-line ParameterError if it does not parse.
    """
    if "=" not in text:
        raise ParameterError(f"--set expects name=value, got {text!r}")
    name, raw = text.split("=", 1)
    name = name.strip()
    try:
        value = yaml.load(raw, Loader=_Loader)
    except yaml.YAMLError:
        raise ParameterError(f"--set {name}: cannot parse value {raw!r}") from None
    return name, value


def dump_parameter_file(sections, path):
    """Write parameter sections as a ros__parameters YAML file with explicit types (no aliases).

    Parameters
    ----------
    sections : dict
        {node: {dotted name: value}}.
    path : str or os.PathLike
        Output file.
    """
    doc = {node: {"ros__parameters": dict(sorted(params.items()))} for node, params in sections.items()}
    with open(path, "w", encoding="utf-8") as f:
        yaml.dump(doc, f, Dumper=_NoAliasDumper, sort_keys=False, default_flow_style=None)


class _NoAliasDumper(yaml.SafeDumper):
    """The ROS parameter parser does not support YAML aliases."""

    def ignore_aliases(self, data):
        return True
