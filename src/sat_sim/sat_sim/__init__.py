"""Run tooling: scenarios and parameters, lockstep launcher, MCAP recorder, in-process driver."""
