"""Benchmark section h: MuJoCo comparison (benchmarks/README.md)."""

from __future__ import annotations

import numpy as np

from common import Setup, median, timed

QUOTED_MUJOCO = "about 5 ms per simulated second at a 1 ms Euler step"

KEY = 'h_mujoco'
TITLE = 'MuJoCo comparison'


MJCF = """
<mujoco model="robodolphin-4link-planar">
  <!-- comparable to the paper's robot: 4 links in a vertical plane, free head
       (x, z slides + pitch hinge), 3 hinge joints driven by position servos;
       inertia-based fluid model (geoms have fluidshape none), no gravity
       (weight and buoyancy cancel in the paper's model). -->
  <option timestep="0.001" integrator="Euler" density="1000" viscosity="0.0009" gravity="0 0 0"/>
  <worldbody>
    <body name="head" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="pitch" type="hinge" axis="0 1 0"/>
      <geom type="box" size="0.18 0.09 0.09" mass="7.23"/>
      <body name="l2" pos="-0.18 0 0">
        <joint name="j1" type="hinge" axis="0 1 0"/>
        <geom type="box" size="0.05 0.02 0.04" pos="-0.05 0 0" mass="0.0845"/>
        <body name="l3" pos="-0.10 0 0">
          <joint name="j2" type="hinge" axis="0 1 0"/>
          <geom type="box" size="0.05 0.02 0.04" pos="-0.05 0 0" mass="0.0845"/>
          <body name="fluke" pos="-0.10 0 0">
            <joint name="j3" type="hinge" axis="0 1 0"/>
            <geom type="box" size="0.06 0.12 0.005" pos="-0.03 0 0" mass="0.4845"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="j1" kp="50"/>
    <position joint="j2" kp="20"/>
    <position joint="j3" kp="20"/>
  </actuator>
</mujoco>
"""


def run(S: Setup, quick: bool, nproc: int = 1) -> dict:
    quoted = {"measured": False, "quoted_reference": QUOTED_MUJOCO,
              "quoted_ms_per_simulated_second": 5.0,
              "note": "quoted in the issue, NOT measured here"}
    try:
        import mujoco
    except ImportError as e:
        out = {"available": False, "reason": f"mujoco not importable: {e}", **quoted}
        out["figures"] = [["MuJoCo 4-link chain, fluid model, 1 ms Euler",
                           f"not available; quoted (not measured): {QUOTED_MUJOCO}"]]
        return out
    m = mujoco.MjModel.from_xml_string(MJCF)
    d = mujoco.MjData(m)
    sim_s = 1.0 if quick else 10.0
    n = int(round(sim_s / m.opt.timestep))
    # the fitted gait's joint angles as the servo set points
    t = np.arange(n) * m.opt.timestep
    ctrl = np.asarray(S.gait_py.theta(t), dtype=float)
    out = {"available": True, "measured": True, "mujoco": mujoco.__version__, "timestep": m.opt.timestep,
           "integrator": "Euler", "fluid": "inertia-based (density 1000, viscosity 9e-4)",
           "simulated_seconds": sim_s, "steps": n, "model": "4 boxes, masses as Table 1, position servos",
           "quoted_reference": QUOTED_MUJOCO}
    # (1) mj_step alone in a Python loop, set points written each step
    def loop():
        mujoco.mj_resetData(m, d)
        for i in range(n):
            d.ctrl[:] = ctrl[i]
            mujoco.mj_step(m, d)

    runs = [timed(loop)[:2] for _ in range(3)]
    out["python_loop_ms_per_simulated_second"] = 1e3 * median([r[0] for r in runs]) / sim_s
    out["python_loop_cpu_ms_per_simulated_second"] = 1e3 * median([r[1] for r in runs]) / sim_s
    out["mean_forward_speed"] = float(d.qpos[0] / d.time) if d.time > 0 else None
    # (2) the C-side rollout (no Python per step), if this version has it
    try:
        from mujoco import rollout
        mujoco.mj_resetData(m, d)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        s0 = np.zeros(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, s0, spec)
        ws, cs = [], []
        for _ in range(3):
            w, c, _r = timed(rollout.rollout, m, d, s0[None, :], ctrl[None, :, :])
            ws.append(w)
            cs.append(c)
        out["rollout_ms_per_simulated_second"] = 1e3 * median(ws) / sim_s
        out["rollout_cpu_ms_per_simulated_second"] = 1e3 * median(cs) / sim_s
        out["us_per_step"] = 1e6 * median(ws) / n
    except Exception as e:  # noqa: BLE001 - optional API
        out["rollout_error"] = repr(e)
    out["figures"] = [["MuJoCo 4-link chain, fluid model, 1 ms Euler (measured)",
                       f"{out['python_loop_ms_per_simulated_second']:.2f} ms per simulated s (Python loop, "
                       f"CPU {out['python_loop_cpu_ms_per_simulated_second']:.2f})"
                       + (f", {out['rollout_ms_per_simulated_second']:.2f} ms (C rollout, "
                          f"{out['us_per_step']:.2f} us per step)" if "us_per_step" in out else "")
                       + f"; quoted: {QUOTED_MUJOCO}"]]
    return out
