#!/usr/bin/env python
"""Write the paper's commanded gait for the lanes run benchmark (benchmarks/lanes/README.md):
omega (rad/s), then its 3 x 25 Fourier coefficients (per joint a0, a1, b1, ..., a12, b12).

    python benchmarks/lanes/gait_file.py OUT
"""

import sys

import numpy as np

import robodolphin as rd


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("gait_file: give the output path", file=sys.stderr)
        return 2
    g = rd.config.gait(rd.load_config())
    c = np.asarray(g.coeffs, dtype=float)
    if c.shape != (3, 25):
        print(f"gait_file: the benchmark is for 3 joints x 12 harmonics, the gait has {c.shape}", file=sys.stderr)
        return 2
    t = 0.123  # the layout the benchmark assumes: theta_j(t) = a0 + sum a_k cos(k w t) + b_k sin(k w t)
    k = np.arange(1, 13)
    theta = c[:, 0] + c[:, 1::2] @ np.cos(k * g.omega * t) + c[:, 2::2] @ np.sin(k * g.omega * t)
    if not np.allclose(theta, np.asarray(g.theta(t)).reshape(-1), rtol=1e-12, atol=1e-14):
        print("gait_file: the coefficients' layout is not a0, a1, b1, ...", file=sys.stderr)
        return 2
    with open(argv[0], "w") as f:
        f.write(repr(float(g.omega)) + "\n" + "\n".join(repr(float(x)) for x in c.reshape(-1)) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
