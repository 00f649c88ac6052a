"""Seeded, named random streams.

Each model draws from its own stream, derived from the run seed and a fixed stream name with
numpy's SeedSequence, so a run's draws do not depend on which process (DDS node, in-process
driver, batch worker) makes them, nor on the order in which models are created.
"""
import zlib

import numpy as np

STREAMS = ("dynamics.plant", "environment.plant", "sensors.bias", "sensors.noise", "sensors.wheel_noise", "initial_state",
           "campaign.pitch", "montecarlo.epoch")


def stream_seed_sequence(seed, stream):
    """SeedSequence of one named stream of a run (stable across processes and Python versions).

    Parameters
    ----------
    seed : int
        Run seed.
    stream : str
        Stream name, one of `STREAMS`.

    Returns
    -------
    numpy.random.SeedSequence
        Entropy `seed`, spawn key crc32(`stream`).
    """
    if stream not in STREAMS:
        raise ValueError(f"unknown random stream {stream!r}")
    return np.random.SeedSequence(entropy=int(seed), spawn_key=(zlib.crc32(stream.encode()),))


def stream_rng(seed, stream):
    """Random generator (PCG64) of one named stream of a run.

    Parameters
    ----------
    seed : int
        Run seed.
    stream : str
        Stream name, one of `STREAMS`.

    Returns
    -------
    numpy.random.Generator
        The stream's generator.
    """
    return np.random.Generator(np.random.PCG64(stream_seed_sequence(seed, stream)))


def bounded_draw(rng, bound, size, distribution):
    """Draw errors within +-bound (the Table 2 factors, A-21).

    Parameters
    ----------
    rng : numpy.random.Generator
        Generator to draw from.
    bound : array_like
        Bound b (any unit), broadcast against `size`.
    size : int or tuple of int
        Shape of the draw.
    distribution : {"uniform", "gaussian", "max", "none"}
        Uniform in [-b, b]; Gaussian with b = 3 sigma, clipped to +-b; +b (worst case); 0.

    Returns
    -------
    ndarray, shape `size`
        The errors, unit of `bound`.
    """
    bound = np.asarray(bound, dtype=float)
    if distribution == "uniform":
        return rng.uniform(-1.0, 1.0, size) * bound
    if distribution == "gaussian":
        return np.clip(rng.standard_normal(size) / 3.0, -1.0, 1.0) * bound
    if distribution == "max":
        return np.broadcast_to(bound, size).astype(float).copy()
    if distribution == "none":
        return np.zeros(size)
    raise ValueError(f"unknown error distribution {distribution!r}")
