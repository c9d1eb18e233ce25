#!/usr/bin/env python3
"""Replay a policy exported by `pronk export` in MuJoCo: sim-to-sim in the protocol of `pronk eval`.

What it does
------------
Loads FILE.onnx and its deployment JSON (FILE.onnx.json, written beside it
by `pronk export`) and runs the policy, deterministically (the action mean,
as `pronk eval` does), in MuJoCo on the A1 built from the same URDF as
pronk's (benches/mujoco_rollout.py's model: exact inertials, pronk's contact
spheres only, flat ground). One trial per commanded forward speed, each
`--seconds` long from the standing pose, as `pronk eval --speeds`:

* Commands: forward speed v, no lateral speed, the heading held at its start
  (yaw rate = clip(0.5 * wrap(0 - yaw), -1, 1) rad/s, legged_gym's
  controller, as pronk's eval).
* Observations: rebuilt from MuJoCo's state in the JSON's slot order and
  scales (the legged_gym preset: base linear and angular velocity in the
  base frame, projected gravity, the scaled command, joint positions minus
  the default, joint velocities, the last actions; clipped to +-clip).
  Only the presets whose slots this script knows are accepted (legged_gym).
* Actions: clipped to +-clip, joint target = default + scale * action, held
  for `decimation` physics steps of `physics_dt`, after `delay_policy_steps`
  policy steps of delay.
* Torques: computed here every physics step with pronk's motor model from
  the JSON (PD kp (q* - q) - kd qd, the DC-motor torque-speed bounds, the
  effort limit, joint damping), applied through torque actuators. pronk
  treats the PD's velocity term implicitly where unsaturated; here it is
  explicit (kd = 0.5 at 5 ms is far inside the explicit stability bound).
* Fall (as pronk's terminations): the base sphere pressing on the ground
  with more than 1 N, or the tilt |g_xy| > 0.8.
* Measured per trial: whether and when it fell, the mean forward speed
  (base frame) and mean |v - v_x| after a 1 s warm-up, the distance
  travelled in the plane. The success rate is the fraction of trials
  without a fall (Bellegarda et al.'s protocol, as `pronk eval`).

How to run
----------
    pronk export --run runs/a1 --onnx /tmp/a1.onnx
    python3 benches/mujoco_policy_replay.py --policy /tmp/a1.onnx --speeds 0.5,1.0 --seconds 20
    python3 benches/mujoco_policy_replay.py --policy /tmp/a1.onnx --json out.json

Needs `pip install mujoco onnxruntime`. `--json PATH` refuses to overwrite.
Only the A1 (the model builder of benches/mujoco_rollout.py) is supported.
"""

import argparse
import json
import math
import os
import sys
import tomllib

import mujoco
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mujoco_rollout import DEFAULTS, build_model  # noqa: E402

WARMUP_S = 1.0  # s, not counted in the speed figures (pronk eval's warm-up)
FALL_FORCE = 1.0  # N, pronk's terminations.contact_force on the base sphere
FALL_TILT = 0.8  # pronk's terminations.max_tilt_sin
KNOWN_SLOTS = {
    "base_lin_vel", "base_ang_vel", "projected_gravity", "command_vx_vy_wz",
    "joint_pos_minus_default", "joint_vel", "last_actions",
}


def fail(msg):
    print(f"error: {msg}", file=sys.stderr)
    sys.exit(2)


def load_deployment(onnx_path):
    meta_path = onnx_path + ".json"
    if not os.path.isfile(onnx_path):
        fail(f"--policy {onnx_path}: file not found")
    if not os.path.isfile(meta_path):
        fail(f"{meta_path}: not found (pronk export writes it beside the model)")
    with open(meta_path) as f:
        meta = json.load(f)
    if meta.get("robot") != "a1":
        fail(f"{meta_path}: robot {meta.get('robot')!r}; this script builds the A1 only")
    slots = [s["name"] for s in meta["observation"]["frame"]]
    unknown = [s for s in slots if s not in KNOWN_SLOTS]
    if unknown or meta["observation"]["history_frames"] != 1:
        fail(f"{meta_path}: observation slots {unknown or slots} (history "
             f"{meta['observation']['history_frames']}) are not the legged_gym preset")
    if meta["model"].get("recurrent_state"):
        fail(f"{meta_path}: a recurrent policy; this script replays feed-forward ones")
    if meta["action"]["space"] != "joint":
        fail(f"{meta_path}: action space {meta['action']['space']!r}; joint actions only")
    return meta


def quat_to_rot(q_wxyz):
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, q_wxyz)
    return m.reshape(3, 3)


class Replay:
    """One MuJoCo A1 driven by the exported policy."""

    def __init__(self, meta, session):
        with open(DEFAULTS, "rb") as f:
            self.defaults = tomllib.load(f)
        self.model, names = build_model(self.defaults, torque_actuators=True)
        self.model.opt.timestep = meta["physics_dt"]
        self.meta = meta
        self.session = session
        by_name = {j["name"]: j for j in meta["joints"]}
        if sorted(by_name) != sorted(names):
            fail(f"joints {sorted(by_name)} of the JSON are not the URDF's {sorted(names)}")
        # pronk's joint order (the JSON's), and where each sits in MuJoCo.
        self.order = [j["name"] for j in meta["joints"]]
        self.qadr = [self.model.joint(n).qposadr[0] for n in self.order]
        self.dadr = [self.model.joint(n).dofadr[0] for n in self.order]
        self.act_of = [self.model.actuator(n).id for n in self.order]
        col = lambda k: np.array([by_name[n][k] for n in self.order])
        self.default, self.kp, self.kd = col("default_position"), col("kp"), col("kd")
        self.effort, self.damping = col("effort_limit"), col("damping")
        self.motor = meta["motor"]
        self.base_geom = self.model.geom("base_sphere").id
        self.ground = self.model.geom("ground").id

    def torques(self, q, qd, target):
        tau = self.kp * (target - q) - self.kd * qd
        if self.motor["model"] == "dc_motor":
            s, v = self.motor["saturation_effort"], self.motor["velocity_limit"]
            hi = np.minimum(np.maximum(s * (1.0 - qd / v), 0.0), self.effort)
            lo = np.maximum(np.minimum(s * (-1.0 - qd / v), 0.0), -self.effort)
        else:
            hi, lo = self.effort, -self.effort
        return np.minimum(np.maximum(tau, lo), hi) - self.damping * qd

    def observe(self, d, command, last_actions):
        k = self.meta["observation"]["scales"]
        rot = quat_to_rot(d.qpos[3:7])  # world from base
        parts = {
            "base_lin_vel": rot.T @ d.qvel[0:3] * k["lin_vel"],
            "base_ang_vel": d.qvel[3:6] * k["ang_vel"],
            "projected_gravity": rot.T @ np.array([0.0, 0.0, -1.0]),
            "command_vx_vy_wz": command * np.array([k["lin_vel"], k["lin_vel"], k["ang_vel"]]),
            "joint_pos_minus_default": (d.qpos[self.qadr] - self.default) * k["dof_pos"],
            "joint_vel": d.qvel[self.dadr] * k["dof_vel"],
            "last_actions": last_actions,
        }
        obs = np.concatenate([parts[s["name"]] for s in self.meta["observation"]["frame"]])
        return np.clip(obs, -k["clip"], k["clip"]).astype(np.float32)

    def base_force(self, d):
        f = np.zeros(6)
        total = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            if {c.geom1, c.geom2} == {self.base_geom, self.ground}:
                mujoco.mj_contactForce(self.model, d, i, f)
                total += np.linalg.norm(f[:3])
        return total

    def trial(self, speed, seconds):
        m, meta = self.model, self.meta
        d = mujoco.MjData(m)
        d.qpos[:3] = [0.0, 0.0, self.defaults["stand"]["base_height"]]
        d.qpos[3:7] = [1.0, 0.0, 0.0, 0.0]
        d.qpos[self.qadr] = self.default
        mujoco.mj_forward(m, d)
        a = meta["action"]
        nj = len(self.order)
        last = np.zeros(nj, dtype=np.float32)
        queue = [np.zeros(nj, dtype=np.float32)] * a["delay_policy_steps"]
        steps = max(1, round(seconds / meta["policy_dt"]))
        warmup = round(WARMUP_S / meta["policy_dt"])
        start = d.qpos[:2].copy()
        end = start
        speeds, errors, fell_at = [], [], None
        for k in range(steps):
            rot = quat_to_rot(d.qpos[3:7])
            yaw = math.atan2(rot[1, 0], rot[0, 0])
            wrapped = (0.0 - yaw + math.pi) % (2.0 * math.pi) - math.pi
            command = np.array([speed, 0.0, np.clip(0.5 * wrapped, -1.0, 1.0)])
            obs = self.observe(d, command, last)
            (action,) = self.session.run(None, {"obs": obs[None]})
            action = np.clip(action[0], -a["clip"], a["clip"])
            last = action
            queue.append(action)
            applied = queue.pop(0)
            target = self.default + a["scale"] * applied
            for _ in range(meta["decimation"]):
                tau = self.torques(d.qpos[self.qadr], d.qvel[self.dadr], target)
                d.ctrl[self.act_of] = tau
                mujoco.mj_step(m, d)
            rot = quat_to_rot(d.qpos[3:7])
            g = rot.T @ np.array([0.0, 0.0, -1.0])
            if self.base_force(d) > FALL_FORCE or math.hypot(g[0], g[1]) > FALL_TILT:
                fell_at = (k + 1) * meta["policy_dt"]
                break
            vx = (rot.T @ d.qvel[0:3])[0]
            if k >= warmup:
                speeds.append(vx)
                errors.append(abs(speed - vx))
            end = d.qpos[:2].copy()
        return {
            "command": speed,
            "fell_at": fell_at,
            "mean_speed": float(np.mean(speeds)) if speeds else float("nan"),
            "tracking_error": float(np.mean(errors)) if errors else float("nan"),
            "distance": float(np.linalg.norm(end - start)),
        }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--policy", required=True, help="FILE.onnx from pronk export")
    parser.add_argument("--speeds", default="0.5,1.0", help="forward commands, m/s (default 0.5,1.0)")
    parser.add_argument("--seconds", type=float, default=20.0, help="trial length, s (default 20)")
    parser.add_argument("--json", metavar="PATH", help="write the report here (must not exist)")
    args = parser.parse_args()
    try:
        speeds = [float(s) for s in args.speeds.split(",")]
    except ValueError:
        fail(f"--speeds {args.speeds!r}: not a comma-separated list of numbers")
    if not all(math.isfinite(s) and abs(s) <= 10.0 for s in speeds):
        fail(f"--speeds {args.speeds!r}: each must be finite, within +-10 m/s")
    if not (math.isfinite(args.seconds) and 0 < args.seconds <= 3600):
        fail(f"--seconds {args.seconds}: must be in (0, 3600]")
    if args.json and os.path.exists(args.json):
        fail(f"--json {args.json}: file exists, refusing to overwrite it")
    import onnxruntime

    meta = load_deployment(args.policy)
    session = onnxruntime.InferenceSession(args.policy, providers=["CPUExecutionProvider"])
    replay = Replay(meta, session)
    trials = [replay.trial(v, args.seconds) for v in speeds]
    print(f"MuJoCo {mujoco.__version__}, {args.policy}, {args.seconds:g} s trials")
    print(f"{'cmd m/s':>8} {'mean m/s':>9} {'|err| m/s':>10} {'dist m':>8} {'fell at':>8}")
    for t in trials:
        fell = "-" if t["fell_at"] is None else f"{t['fell_at']:.2f} s"
        print(f"{t['command']:8.2f} {t['mean_speed']:9.3f} {t['tracking_error']:10.3f} "
              f"{t['distance']:8.2f} {fell:>8}")
    success = sum(t["fell_at"] is None for t in trials) / len(trials)
    print(f"success rate {success:.2f} ({len(trials)} trials)")
    if args.json:
        with open(args.json, "x") as f:
            json.dump({"engine": f"mujoco {mujoco.__version__}", "policy": args.policy,
                       "seconds": args.seconds, "success_rate": success, "trials": trials}, f,
                      indent=2)


if __name__ == "__main__":
    main()
