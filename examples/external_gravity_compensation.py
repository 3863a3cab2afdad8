#!/usr/bin/env python3
"""The paper's gravity-compensation controller (Sambhav et al. 2022, eq. 9) as an external
exoloop controller: one JSON request per control step on stdin, one JSON answer on stdout.

    tau = (m g l_c + M g l_l) sin(theta)

with the controller's own estimates (Table 1 of the paper) and the hand load given by --load-kg.
It computes exactly what the built-in `gravity_compensation` does, so a run with it writes the
same numbers, bit for bit (examples/external_controller.toml; a test checks it).
"""
import argparse
import json
import math
import sys


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--load-kg", type=float, default=0.0, help="hand load estimate M, kg")
    p.add_argument("--forearm-mass-kg", type=float, default=1.53)
    p.add_argument("--forearm-com-m", type=float, default=0.18)
    p.add_argument("--load-distance-m", type=float, default=0.35)
    p.add_argument("--g", type=float, default=9.80665)
    a = p.parse_args()
    # the same expression, in the same order, as exo_device::GravityCompensation
    amplitude = a.g * (a.forearm_mass_kg * a.forearm_com_m + a.load_kg * a.load_distance_m)
    for line in sys.stdin:
        request = json.loads(line)
        moment = amplitude * math.sin(request["q_rad"])
        sys.stdout.write(json.dumps({"moment_n_m": moment}) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
