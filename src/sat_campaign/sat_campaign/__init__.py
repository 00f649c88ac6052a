"""Accuracy campaigns of paper A (issue 5): the error-budget method [A, sec. 9, eq. (12)] and a
full Monte Carlo, on the linearised pitch model [A, eqs. (13)-(18)] and on the three-axis
simulation (`sat_sim.driver.InProcessDriver`), batched per chunk of runs and distributed on Dask.
No rclpy here; the DDS re-run of one run goes through `sat_sim.launcher`."""
