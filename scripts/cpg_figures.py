"""The CPG's start from rest and speed change, and a controller's step response (issue #21's note
figures, docs/model.md §18-19).

The paper's robot, its fitted gait as the CPG's shape: from rest (r = 0, joints straight) 15 s at
the fitted frequency (2.22 Hz), then the drive frequency stepped to 1.3 x for 15 s, then the
amplitude to 0.7 for 15 s; the joints' angles, the amplitude state, the speed. Then the
speed-through-frequency loop's step response (robodolphin control's defaults). Writes
docs/figures/cpg_start_speed_change.png and docs/figures/control_step_response.png and prints
the numbers (JSON).

    .venv/bin/python scripts/cpg_figures.py [--out docs/figures]
"""

from __future__ import annotations

import argparse
import json
import math
import os

import numpy as np

import robodolphin as rd
from robodolphin import _core, control, figures


PHASE_S = 15.0  # each phase's length, s


def cpg_run(cfg) -> dict:
    shape = rd.config.core_gait(rd.config.gait(cfg))
    robot = rd.config_robot(cfg)
    f0 = shape.omega / (2 * math.pi)
    cpg = _core.Cpg(shape, f0)
    phases = [("start from rest, f = %.2f Hz" % f0, cpg), ("f x 1.3", cpg.with_drive(frequency=1.3 * f0)),
              ("f x 1.3, A = 0.7", cpg.with_drive(frequency=1.3 * f0, amplitude=0.7))]
    t, q, r, u, x, y0, t0, marks = [], [], [], [], [], None, 0.0, []
    J = shape.joints
    for name, c in phases:
        g = c.gait()
        kw = dict(t0=t0, y0=y0) if y0 is not None else {}
        res = _core.simulate(robot, g, periods=PHASE_S / g.period, samples_per_period=60, **kw)
        t.append(res.t)
        q.append(res.q[:, 3:])
        u.append(res.u[:, 0])
        x.append(res.q[:, 0])
        marks.append((t0, name))
        y0, t0 = res.y_end, res.t[-1]
        r.append(np.array(y0[6 + J:6 + 2 * J]))
    t = np.concatenate(t)
    q = np.concatenate(q)
    u = np.concatenate(u)
    x = np.concatenate(x)
    # Each phase has 60 samples per its own beat: the head's mean speed over the last 60 samples.
    beat = np.full_like(t, np.nan)
    beat[60:] = (x[60:] - x[:-60]) / (t[60:] - t[:-60])
    return dict(t=t, q=q, u=u, beat=beat, marks=marks, r_end=[x.tolist() for x in r], f0=f0, shape=shape)


def cpg_figure(run, fig=None):
    """Top: the joints' angles over the first 2.5 s of each phase (the transitions); bottom: the
    forward speed over the whole run.  Returns the Figure."""
    fig = figures.new_figure(9, 6) if fig is None else fig
    axd = fig.subplot_mosaic([["p0", "p1", "p2"], ["s", "s", "s"]], height_ratios=[1, 1.1])
    t, q = run["t"], run["q"]
    for k, (t0, name) in enumerate(run["marks"]):
        a = axd[f"p{k}"]
        sel = (t >= t0 - 0.5) & (t <= t0 + 2.5)
        for j in range(q.shape[1]):
            a.plot(t[sel], np.degrees(q[sel, j]), lw=0.9, label=f"joint {j + 2}")
        a.axvline(t0, color="k", lw=0.6, ls=":")
        a.set_title(name, fontsize=8)
        a.set_xlabel("time (s)")
        axd["s"].axvline(t0, color="k", lw=0.6, ls=":")
    axd["p0"].set_ylabel("joint angle (deg)")
    axd["p0"].legend(fontsize=6, loc="lower left")
    axd["s"].plot(t, run["u"], lw=0.6, color="0.6", label="$u_1$, instantaneous")
    axd["s"].plot(t, run["beat"], lw=1.2, color="C0", label="mean over the last beat")
    axd["s"].set_ylabel("forward speed (m/s)")
    axd["s"].set_xlabel("time (s)")
    axd["s"].legend(fontsize=7)
    fig.suptitle("CPG gait on the paper's robot: start from rest, frequency step, amplitude step", fontsize=9)
    return fig


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join("docs", "figures"))
    args = ap.parse_args(argv)
    cfg = rd.load_config()
    run = cpg_run(cfg)
    p1 = os.path.join(args.out, "cpg_start_speed_change.png")
    figures.save(cpg_figure(run), p1)
    t, u = run["t"], run["u"]
    means = {}
    for (a, name), b in zip(run["marks"], [m[0] for m in run["marks"][1:]] + [t[-1]]):
        i = int(np.searchsorted(t, b)) - 1
        means[name] = float(run["beat"][i])  # the last beat of each phase
    resp = control.step_response(cfg, "speed-frequency")
    p2 = os.path.join(args.out, "control_step_response.png")
    figures.save(control.step_figure(resp), p2)
    print(json.dumps({"figures": [p1, p2], "mean_speed_over_the_last_beat_m_per_s": means, "r_end": run["r_end"],
                      "step_response": {k: (float(v) if not isinstance(v, bool) else v) for k, v in resp.figures.items()},
                      "settings": {k: v for k, v in resp.settings.items() if k != "measurement"}}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
