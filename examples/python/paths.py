# Run AGGREGATION with an exploring, trail-laying FSM and plot the robots' paths.
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

import habanero

fsm = "--nstates 1 --s0 0 --rwm0 50 --phe0 2"
r = habanero.run_mission(fsm, mission="aggregation", seed=1, record=True)
t = r["trajectory"]  # [step, robot, x y z yaw pitch roll]
plt.plot(t[:, :, 0], t[:, :, 1], linewidth=0.8)
plt.axis("equal")
plt.title(f"AGGREGATION, seed 1: score {r['score']:.1f}")
plt.savefig(sys.argv[1] if len(sys.argv) > 1 else "paths.png", dpi=120)
