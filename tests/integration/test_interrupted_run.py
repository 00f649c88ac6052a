"""Issue 6 item 2: SIGINT of the whole run (Ctrl-C on run_sim.sh) stops every node and leaves a
valid, readable bag with metadata.yaml; the summary says the run was interrupted."""
import glob
import os
import signal
import subprocess
import time

import numpy as np

from satsim_testing import ROOT
from sat_sim import bag as B


def test_ctrl_c_leaves_a_readable_bag(dds_env):
    out = dds_env / "runs"
    proc = subprocess.Popen([os.path.join(ROOT, "scripts", "run_sim.sh"), "--scenario", "reference_bdot",
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            # a terminal's Ctrl-C reaches a process whose SIGINT is not ignored; a
                            # suite started in the background (nohup, `&`) inherits SIG_IGN
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    tick = -1
    while time.monotonic() < deadline and tick < 2000:
        time.sleep(0.2)
        files = glob.glob(str(out / "*" / "logs" / "dynamics.tick"))
        if files:
            try:
                tick = int(open(files[0]).read().strip() or -1)
            except ValueError:
                pass
    assert tick >= 2000, "the run did not start"
    os.killpg(proc.pid, signal.SIGINT)            # what Ctrl-C in the terminal does
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 1 and "interrupted" in stderr and "Traceback" not in stderr
    bag = glob.glob(str(out / "*" / "bag"))[0]
    assert os.path.exists(os.path.join(bag, "metadata.yaml"))
    truth = B.truth_arrays(bag)
    assert 2000 <= len(truth["t_s"]) < 17651
    assert np.array_equal(truth["t_s"], np.arange(len(truth["t_s"]), dtype=float))
    leftovers = subprocess.run(["pgrep", "-f", str(out)], capture_output=True, text=True).stdout.split()
    assert leftovers == []
