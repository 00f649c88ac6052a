"""Simulation time as integer nanoseconds.

Every node and the in-process driver derive time from an integer step counter, t_ns = i * dt_ns,
so that the DDS graph and the in-process driver evaluate the physics at bit-identical times and a
message stamp (sec, nanosec) maps back to the step index exactly.
"""
NS_PER_S = 1_000_000_000


def seconds_to_ns(t_s):
    """Convert seconds to integer nanoseconds, refusing values that are not whole nanoseconds.

    Parameters
    ----------
    t_s : float
        Time [s].

    Returns
    -------
    int
        Time [ns]; ValueError if `t_s` is not a whole number of nanoseconds.
    """
    ns = round(t_s * NS_PER_S)
    if abs(ns - t_s * NS_PER_S) > 1e-3 * max(1.0, abs(t_s)):
        raise ValueError(f"{t_s!r} s is not a whole number of nanoseconds")
    return int(ns)


def ns_to_seconds(t_ns):
    """Float seconds of an integer nanosecond time (the one conversion everybody uses).

    Parameters
    ----------
    t_ns : int
        Time [ns].

    Returns
    -------
    float
        Time [s].
    """
    return t_ns / NS_PER_S


def stamp_from_ns(t_ns):
    """builtin_interfaces/Time fields of a non-negative nanosecond time.

    Parameters
    ----------
    t_ns : int
        Time [ns], >= 0.

    Returns
    -------
    sec, nanosec : int
        Whole seconds and the remaining nanoseconds.
    """
    sec, nsec = divmod(int(t_ns), NS_PER_S)
    return sec, nsec


def ns_from_stamp(sec, nanosec):
    """Integer nanoseconds of a builtin_interfaces/Time.

    Parameters
    ----------
    sec : int
        Whole seconds.
    nanosec : int
        Nanoseconds.

    Returns
    -------
    int
        Time [ns].
    """
    return int(sec) * NS_PER_S + int(nanosec)


def tick_of_ns(t_ns, tick_ns):
    """Control-tick index of a stamp.

    Parameters
    ----------
    t_ns : int
        Stamp [ns].
    tick_ns : int
        Control period [ns].

    Returns
    -------
    int or None
        t_ns / tick_ns when the stamp is on a tick, else None.
    """
    k, rem = divmod(int(t_ns), int(tick_ns))
    return k if rem == 0 else None
