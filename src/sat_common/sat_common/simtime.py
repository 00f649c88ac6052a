"""Simulation time as integer nanoseconds.

Every node and the in-process driver derive time from an integer step counter, t_ns = i * dt_ns,
so that the DDS graph and the in-process driver evaluate the physics at bit-identical times and a
message stamp (sec, nanosec) maps back to the step index exactly.
"""
NS_PER_S = 1_000_000_000


def seconds_to_ns(t_s):
    """Convert seconds to integer nanoseconds, refusing values that are not whole nanoseconds."""
    ns = round(t_s * NS_PER_S)
    if abs(ns - t_s * NS_PER_S) > 1e-3 * max(1.0, abs(t_s)):
        raise ValueError(f"{t_s!r} s is not a whole number of nanoseconds")
    return int(ns)


def ns_to_seconds(t_ns):
    """Float seconds of an integer nanosecond time (the one conversion everybody uses)."""
    return t_ns / NS_PER_S


def stamp_from_ns(t_ns):
    """(sec, nanosec) of builtin_interfaces/Time for a non-negative nanosecond time."""
    sec, nsec = divmod(int(t_ns), NS_PER_S)
    return sec, nsec


def ns_from_stamp(sec, nanosec):
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(sec) * NS_PER_S + int(nanosec)


def tick_of_ns(t_ns, tick_ns):
    """Control-tick index of a stamp, or None when the stamp is not on a tick."""
    k, rem = divmod(int(t_ns), int(tick_ns))
    return k if rem == 0 else None
