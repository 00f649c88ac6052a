"""Parameter schema of the controller node."""
from sat_common.parameters import Param, ParameterSchema, positive

CONTROLLER = ParameterSchema("controller", [
    Param("mode", "bdot", "control law", choices=("bdot",)),
    Param("bdot.gain_Am2_s_per_T", 1.0e7, "B-dot gain k (reference value)", "A m^2 s/T", positive),
    Param("dipole_limit_Am2", 10.0, "magnetorquer limit per axis [A, sec. 10.2]", "A m^2", positive),
    Param("saturation", "clip", "per-axis clipping, or scaling that keeps the direction",
          choices=("clip", "scale")),
])
