"""The heading loop's step response (issue #21 item 4, docs/model.md §19.4): the report's turning
robot (the paper's body, five links, a yaw joint at the peduncle) from its straight steady cycle, the
heading setpoint stepped 0 -> 45 deg at 1 s, `robodolphin control --loop heading`'s defaults.  Writes
docs/figures/heading_step_response.png and prints the figures (JSON) of the +45 and -45 deg steps.

    .venv/bin/python scripts/heading_figure.py [--out docs/figures]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import robodolphin as rd
from robodolphin import config as _config, control, figures, heading
from robodolphin.turn import turn as steady_turn


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/figures")
    args = ap.parse_args()
    cfg, _ = heading.heading_config(rd.load_config())
    robot = _config.robot(cfg)
    t0 = time.perf_counter()
    start = steady_turn(cfg, robot=robot, cycle_samples=8)
    t_start = time.perf_counter() - t0
    out = {"start_solve_wall_s": t_start}
    for after in (45.0, -45.0):
        t0 = time.perf_counter()
        r = control.heading_response(cfg, after=after, robot=robot, start=start)
        wall = time.perf_counter() - t0
        out[f"{after:+g}"] = {**{k: r.figures[k] for k in ("rise_time", "overshoot", "settling_time", "steady_error",
                                                            "settled")},
                              **{k: r.settings[k] for k in ("kp", "ki", "kd", "u_min", "u_max", "control_dt",
                                                            "duration", "bias_peak_deg", "final_bias_deg",
                                                            "final_turn_rate_deg_s", "rhs_evals")},
                              "wall_s": wall}
        if after > 0:
            os.makedirs(args.out, exist_ok=True)
            figures.save(control.step_figure(r), os.path.join(args.out, "heading_step_response.png"))
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
