"""Project exception for bad planner input."""


class StereoInputError(ValueError):
    """Invalid input to the stereo planner (one-line message naming the input).

    Raised for inputs that are wrong (negative length, NaN, latitude beyond the orbit's reach,
    an unsorted retarget table, ...). A valid task that cannot be imaged is *not* an error: the
    planner then returns a plan whose :class:`~stereo_planner.planner.Feasibility` says why.
    """
