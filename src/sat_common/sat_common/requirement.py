"""The pointing requirement [A, sec. 2] in one place, for every judge of a run (the bag analysis
`sat_sim.analysis.evaluate`, the requirement Monte Carlo `sat_campaign.requirement`, the batch
metrics `sat_campaign.batch.WindowMetrics`).

- R1: every attitude angle (roll, pitch, yaw relative to the orbital frame, A-2/A-3) within
  +-5 deg, ``REQUIREMENT["angle_deg"]``;
- R2: every body rate relative to the orbital frame (A-1) within +-0.01 deg/s,
  ``REQUIREMENT["rate_deg_s"]``;
- R3: both held for good from no later than 250 min after separation,
  ``REQUIREMENT["acquisition_s"]`` = 15000 s, which is also the start of the steady-state window
  (A-13: from 250 min to the end of the run);
- detumbling (not a requirement, a reported milestone): |omega| below 0.5 deg/s for good,
  ``REQUIREMENT["detumble_rate_deg_s"]``.

Degrees and deg/s here because these are the user-facing limits of the requirement text; the
judges compare them with angles and rates converted to degrees.
"""
REQUIREMENT = {"angle_deg": 5.0, "rate_deg_s": 0.01, "acquisition_s": 250 * 60.0,
               "detumble_rate_deg_s": 0.5}
