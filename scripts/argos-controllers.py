#!/usr/bin/env python3
"""Writes the controllers of the ARGoS3 reference tables (tests/data/argos/controllers.txt).

Lines `label: <FSM string>`: the four FSMs of the original scenario files, each behaviour alone,
each condition in a small two-state machine, and FSMs drawn uniformly from the Habanero
parameter space (the irace grammar of docs/fsm.md: every active parameter uniform in its
domain, probabilities with irace's 4 digits) with a fixed seed, so the file can be made again:

    python3 scripts/argos-controllers.py [--sampled 16] [--seed 2026] > controllers.txt
"""
import argparse
import random

SCENARIOS = {
    "scenario-aggregation":
        "--nstates 4 --s0 1 --phe0 0 --n0 3 --n0x0 0 --c0x0 4 --p0x0 0.82 --n0x1 2 --c0x1 3 "
        "--p0x1 0.47 --n0x2 0 --c0x2 0 --p0x2 0.3 --s1 5 --fov1 1 --vel1 1.0 --phe1 0 --n1 1 "
        "--n1x0 1 --c1x0 2 --p1x0 0.8 --s2 5 --fov2 1 --vel2 1.0 --phe2 0 --n2 2 --n2x0 0 "
        "--c2x0 6 --p2x0 0.52 --f2x0 0 --n2x1 1 --c2x1 5 --p2x1 0.42 --f2x1 1 --l2x1 3 --s3 1 "
        "--phe3 2 --n3 4 --n3x0 2 --c3x0 4 --p3x0 0.82 --n3x1 0 --c3x1 3 --p3x1 0.44 --n3x2 0 "
        "--c3x2 6 --p3x2 0.42 --f3x2 1 --n3x3 1 --c3x3 1 --p3x3 0.46",
    "scenario-decision":
        "--nstates 4 --s0 5 --fov0 1 --vel0 1.0 --phe0 0 --n0 1 --n0x0 0 --c0x0 5 --p0x0 0.04 "
        "--f0x0 0 --l0x0 2 --s1 4 --phe1 2 --n1 1 --n1x0 1 --c1x0 5 --p1x0 0.65 --f1x0 0 "
        "--l1x0 2 --s2 3 --fov2 1 --vel2 1.0 --clr2 3 --phe2 1 --n2 1 --n2x0 1 --c2x0 3 "
        "--p2x0 0.67 --s3 5 --fov3 1 --vel3 1.0 --phe3 2 --n3 3 --n3x0 2 --c3x0 6 --p3x0 0.62 "
        "--f3x0 0 --n3x1 2 --c3x1 3 --p3x1 0.45 --n3x2 0 --c3x2 5 --p3x2 0.57 --f3x2 1 --l3x2 2",
    "scenario-rendezvous":
        "--nstates 3 --s0 3 --fov0 1 --vel0 1.0 --phe0 2 --clr0 2 --n0 2 --n0x0 0 --c0x0 5 "
        "--p0x0 0.99 --f0x0 1 --l0x0 3 --n0x1 0 --c0x1 6 --p0x1 0.95 --f0x1 1 --s1 2 --fov1 1 "
        "--vel1 1.0 --phe1 2 --clr1 2 --n1 1 --n1x0 1 --c1x0 0 --p1x0 0.97 --s2 1 --phe2 2",
    "scenario-stop":
        "--nstates 2 --s0 0 --rwm0 10 --phe0 0 --n0 1 --n0x0 0 --c0x0 1 --p0x0 0.9 --s1 1 --phe1 1",
}

BEHAVIOURS = {
    "exploration-thick": "--nstates 1 --s0 0 --rwm0 50 --phe0 2",
    "stop": "--nstates 1 --s0 1 --phe0 0",
    "goto-blue": "--nstates 1 --s0 2 --clr0 3 --fov0 1 --vel0 1.0 --phe0 1",
    "avoid-green": "--nstates 1 --s0 3 --clr0 2 --fov0 1 --vel0 1.0 --phe0 0",
    "waggle": "--nstates 1 --s0 4 --phe0 0",
    "goto-pheromone-thick": "--nstates 1 --s0 5 --fov0 1 --vel0 1.0 --phe0 2",
    "avoid-pheromone-thick": "--nstates 1 --s0 6 --fov0 0 --vel0 1.0 --phe0 2",
}

# Exploration laying a thin trail; the condition sends it to Stop; Stop returns with p 0.05.
CONDITIONS = {
    "cond-black": "--c0x0 0 --p0x0 0.9",
    "cond-gray": "--c0x0 1 --p0x0 0.9",
    "cond-white": "--c0x0 2 --p0x0 0.05",
    "cond-fixed3": "--c0x0 3 --p0x0 0.02",
    "cond-fixed4": "--c0x0 4 --p0x0 0.02",
    "cond-colour-blue": "--c0x0 5 --p0x0 0.5 --l0x0 3 --f0x0 1",
    "cond-pheromone-front": "--c0x0 6 --p0x0 0.3 --f0x0 0",
}


def condition_machine(condition):
    return ("--nstates 2 --s0 0 --rwm0 20 --phe0 1 --n0 1 --n0x0 0 " + condition +
            " --s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.05")


def sample(rng):
    """One FSM drawn uniformly from the Habanero grammar (irace's first-iteration sampling)."""
    n = rng.randint(1, 4)
    out = [f"--nstates {n}"]
    for i in range(n):
        s = rng.randint(0, 6)
        out.append(f"--s{i} {s}")
        if s == 0:
            out.append(f"--rwm{i} {rng.randint(1, 100)}")
        if s in (2, 3, 5, 6):
            out.append(f"--fov{i} {rng.randint(0, 1)}")
            out.append(f"--vel{i} 1.0")
        if s in (2, 3):
            out.append(f"--clr{i} {rng.randint(2, 3)}")
        out.append(f"--phe{i} {rng.randint(0, 2)}")
        if n > 1:
            k = rng.randint(1, 4)
            out.append(f"--n{i} {k}")
            for j in range(k):
                c = rng.randint(0, 6)
                out.append(f"--n{i}x{j} {rng.randint(0, n - 2)}")
                out.append(f"--c{i}x{j} {c}")
                p = round(rng.random(), 4)
                out.append(f"--p{i}x{j} {p}")
                if c in (5, 6):
                    out.append(f"--f{i}x{j} {rng.randint(0, 1)}")
                if c == 5:
                    out.append(f"--l{i}x{j} {rng.randint(2, 3)}")
    return " ".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sampled", type=int, default=16)
    parser.add_argument("--seed", type=int, default=2026)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    print("# Controllers of the ARGoS3 reference tables (label: FSM string).")
    print(f"# Made by: python3 scripts/argos-controllers.py --sampled {args.sampled} "
          f"--seed {args.seed}")
    for label, fsm in SCENARIOS.items():
        print(f"{label}: {fsm}")
    for label, fsm in BEHAVIOURS.items():
        print(f"{label}: {fsm}")
    for label, condition in CONDITIONS.items():
        print(f"{label}: {condition_machine(condition)}")
    for k in range(args.sampled):
        print(f"sampled-{k + 1:02d}: {sample(rng)}")


if __name__ == "__main__":
    main()
