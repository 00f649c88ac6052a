"""Frame conversions of sat_dynamics.attitude."""
import numpy as np

from sat_dynamics.attitude import attitude_from_orbital, attitude_to_orbital, orbital_frame, quat_rotate

RNG = np.random.default_rng(11)


def test_attitude_from_orbital_inverts_attitude_to_orbital():
    r = RNG.normal(size=(20, 3)) * 7e6
    v = RNG.normal(size=(20, 3)) * 7e3
    q_bo = RNG.normal(size=(20, 4))
    q_bo /= np.linalg.norm(q_bo, axis=1, keepdims=True)
    q_be = attitude_from_orbital(q_bo, r, v)
    back = attitude_to_orbital(q_be, r, v)
    assert np.allclose(back * np.sign(back[:, 3:]), q_bo * np.sign(q_bo[:, 3:]), atol=1e-12)
    # identity relative to the orbital frame: body axes are the orbital axes X0, Y0, Z0 in ECI
    q_id = attitude_from_orbital(np.tile([0.0, 0.0, 0.0, 1.0], (20, 1)), r, v)
    C = orbital_frame(r, v)
    for k in range(3):
        e = np.zeros((20, 3))
        e[:, k] = 1.0
        assert np.allclose(quat_rotate(q_id, e).reshape(-1, 3), C[:, k, :], atol=1e-12)
