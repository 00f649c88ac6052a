"""Compiled backward RK4 sweep of the time-varying Riccati equation (the on-board LQR design of
sat_controller.lqr_design.timevarying_riccati), the build's dominant cost in the requirement
Monte Carlo: one design per run (each run has its own epoch), ~14,000 RK4 steps of 6x6 matrix
products each, which numpy spends ~30 us per step on in call overhead.

The arithmetic is the numpy step's (lqr_design.riccati_backward_step) operation for operation:
every matrix product element is the sum over k in increasing order accumulated by fused
multiply-adds from 0 (c_ij = fma(a_i5, b_5j, ... fma(a_i0, b_0j, 0))), which is what the
OpenBLAS dgemm kernels numpy calls for these 6x6 products compute on x86-64 with FMA (tests/unit/
sat_controller/test_riccati_kernel.py holds the two to the same bits where numpy's BLAS does
so); the element-wise steps are the same IEEE operations in the same order, without contraction.
The FMA is LLVM's llvm.fma intrinsic (a correctly rounded fused multiply-add on every target,
in hardware where it exists), so the result does not depend on the machine.
"""
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

import numpy as np

JIT = dict(cache=True, nogil=True, fastmath=False)


@intrinsic
def fma(typingctx, a, b, c):
    """a * b + c with one rounding (llvm.fma.f64)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(d, [d, d, d]), "llvm.fma.f64")
        return builder.call(fn, args)

    return sig, codegen


DIM = 6     # the state (a, w_rel) of the linear model; fixed, so loops unroll and vectorise


@njit(**JIT)
def _matmul(a, b, out):
    """out = a @ b (DIM x DIM), each element the FMA chain over k = 0 .. DIM - 1."""
    for i in range(DIM):
        for j in range(DIM):
            s = 0.0
            for k in range(DIM):
                s = fma(a[i, k], b[k, j], s)
            out[i, j] = s


@njit(**JIT)
def _matmul_at(a, b, out):
    """out = a.T @ b (DIM x DIM), the same FMA chains."""
    for i in range(DIM):
        for j in range(DIM):
            s = 0.0
            for k in range(DIM):
                s = fma(a[k, i], b[k, j], s)
            out[i, j] = s


@njit(**JIT)
def _rhs(P, A, Q, S, out, w1, w2, w3, w4):
    """out = -(A'P + PA - (P S) P + Q), the numpy expression's order of operations."""
    _matmul_at(A, P, w1)
    _matmul(P, A, w2)
    _matmul(P, S, w3)
    _matmul(w3, P, w4)
    for i in range(DIM):
        for j in range(DIM):
            out[i, j] = -(((w1[i, j] + w2[i, j]) - w4[i, j]) + Q[i, j])


@njit(**JIT)
def riccati_sweep(A, Q, S_tab, h, out):
    """Backward RK4 of -P' = A'P + PA - P S P + Q (DIM x DIM) from P = 0 at t = steps h, S
    sampled every h / 2 in S_tab (2 steps + 1, DIM, DIM); writes P(t_j), j = 0 .. steps - 1,
    into out[j] (out (steps + 1, DIM, DIM); out[steps] is left as given, zeros by the caller)
    and returns out. Each step is lqr_design.riccati_backward_step's, symmetrised.

    Parameters
    ----------
    A : ndarray, shape (DIM, DIM)
        System matrix of the design model.
    Q : ndarray, shape (DIM, DIM)
        State weight.
    S_tab : ndarray, shape (2 steps + 1, DIM, DIM)
        S = B R^-1 B' sampled every h / 2.
    h : float
        Step [s].
    out : ndarray, shape (steps + 1, DIM, DIM)
        Output buffer.

    Returns
    -------
    ndarray, shape (steps + 1, DIM, DIM)
        `out`, with P(t_j) for j < steps.
    """
    steps = (S_tab.shape[0] - 1) // 2
    P = np.zeros((DIM, DIM))
    X = np.empty((DIM, DIM))
    k1 = np.empty((DIM, DIM))
    k2 = np.empty((DIM, DIM))
    k3 = np.empty((DIM, DIM))
    k4 = np.empty((DIM, DIM))
    w1 = np.empty((DIM, DIM))
    w2 = np.empty((DIM, DIM))
    w3 = np.empty((DIM, DIM))
    w4 = np.empty((DIM, DIM))
    half_h = 0.5 * h
    sixth_h = h / 6.0
    for k in range(steps, 0, -1):
        _rhs(P, A, Q, S_tab[2 * k], k1, w1, w2, w3, w4)
        for i in range(DIM):
            for j in range(DIM):
                X[i, j] = P[i, j] - half_h * k1[i, j]
        _rhs(X, A, Q, S_tab[2 * k - 1], k2, w1, w2, w3, w4)
        for i in range(DIM):
            for j in range(DIM):
                X[i, j] = P[i, j] - half_h * k2[i, j]
        _rhs(X, A, Q, S_tab[2 * k - 1], k3, w1, w2, w3, w4)
        for i in range(DIM):
            for j in range(DIM):
                X[i, j] = P[i, j] - h * k3[i, j]
        _rhs(X, A, Q, S_tab[2 * k - 2], k4, w1, w2, w3, w4)
        for i in range(DIM):
            for j in range(DIM):
                X[i, j] = P[i, j] - sixth_h * (((k1[i, j] + 2.0 * k2[i, j]) + 2.0 * k3[i, j]) + k4[i, j])
        for i in range(DIM):
            for j in range(DIM):
                P[i, j] = 0.5 * (X[i, j] + X[j, i])
        out[k - 1] = P
    return out
