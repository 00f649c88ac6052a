#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Accuracy campaigns of paper A (issue 5; docs/campaigns.md).

    accuracy_campaign.py budget     [--model pitch|threeaxis] [--out DIR] [options]
    accuracy_campaign.py montecarlo [--model pitch|threeaxis] [-n N] [--seed S] [--out DIR]
                                    [--scheduler tcp://HOST:PORT | --workers W] [options]
    accuracy_campaign.py report     [--model pitch|threeaxis] [-n N] [--out DIR] [--rpe-window-s S]
                                    [--paper-readings all|supported|none] [--budget-factors F,..]
    accuracy_campaign.py sensitivity [--model pitch|threeaxis] [-n N] [--factors F,..] [--multiples=K,..]
    accuracy_campaign.py apply-budget TABLE.csv [--d-nom D] [--requirement R] [--out DIR]
    accuracy_campaign.py rerun --out DIR --run-id ID [--inprocess]

budget: the paper's method (nominal run, one run per factor at + and - bound, xi, M, sigma,
D_lim of eq. (12)); montecarlo: all factors drawn together, N runs, the 99.73 % quantile with its
CI beside the budget; report: the design-review HTML of the pitch budget (paper side by side, error
classes and indices, summation rules, sensitivities, margins) or of the three-axis hold per axis;
sensitivity: sweeps of each factor's size, ranked effects, regression on the Monte Carlo draws,
absolute contributions; apply-budget: eq. (12) and the summation rules on
a user's error table; rerun: one run alone from its seed (three-axis: over DDS, recorded to a bag).
A killed campaign resumes when the same command is run again.
"""
from sat_campaign.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
