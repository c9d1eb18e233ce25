#!/usr/bin/env python3
"""MuJoCo throughput on the workload of `pronk bench`, for a pronk / MuJoCo ratio.

What it measures
----------------
Env-steps/s (policy steps x envs / wall seconds) and physics-steps/s of
MuJoCo's `mujoco.rollout.Rollout` (a C++ thread pool, `--threads` threads,
default 2) stepping N Unitree A1s (robots/a1.urdf) on flat ground for S
simulated seconds: 5 ms physics step, 4 physics steps per policy step (50 Hz),
PD position actuators (kp 20 N.m/rad, kd 0.5 N.m.s/rad), each env drawing new
uniform random joint targets standing_angle +- 0.25 rad every policy step and
holding them for the 4 physics steps. This is the physics row of
`pronk bench` (src/bench/physics_rate.rs). One warm-up rollout is not timed,
then `--repeats` timed rollouts; the median is reported. The targets and the
output buffers are made before the clock starts (pronk also draws its
targets outside its timer); only the `rollout` call is timed.

Before the benchmark the script checks (a printed sanity check, not a test)
that with the standing targets and no noise the base is still above 0.2 m
after 1 s with feet on the ground, i.e. the robot stands and contacts are
active as in pronk's bench.

How to run
----------
    python3 benches/mujoco_rollout.py --envs 4096 --seconds 1
    python3 benches/mujoco_rollout.py --envs 256 --seconds 1 --threads 2 --repeats 3 --json out.json

`--json PATH` writes the figures and settings as JSON; it refuses to overwrite
an existing file (error, exit status 2).

The model (built with mujoco.MjSpec from the URDF and robots/a1.toml)
-----------------------------------------------------------------------
Same as pronk:
* Links, joints and inertials from robots/a1.urdf exactly (mass, CoM, full
  inertia tensor; MuJoCo diagonalises it). The fixed foot links are fused
  into their calves (compiler fusestatic), as pronk merges fixed links.
  Total mass 12.453 kg (checked at start).
* Floating base (free joint); 12 hinge joints, limited to the URDF ranges;
  URDF joint damping (0) applied; armature from robots/a1.toml [pd] (0.0
  there, so none).
* Collision geometry: only pronk's contact spheres, and only against the
  ground (robot spheres have contype 1 / conaffinity 0, the plane contype 0
  / conaffinity 1, so spheres never collide with each other): a 0.02 m foot
  sphere at each foot link origin, a 0.025 m knee sphere at each calf link
  origin, and a 0.06 m base sphere at the trunk's centre of mass (pronk puts
  the base sphere at the base body's CoM, 13 mm ahead of the trunk origin;
  see find_contacts in src/model/urdf_loader.rs). The URDF's boxes are not
  built. Sphere geoms add no mass (compiler inertiafromgeom = false).
* Infinite ground plane; sliding friction 1.0 on every geom (MuJoCo takes
  the max of the pair's), MuJoCo's default torsional/rolling coefficients
  (0.005, 0.0001) are unused with condim 3.
* Position actuators (MuJoCo `position`: gain kp, bias -kp q - kv qd; kp 20,
  kv 0.5 read from robots/a1.toml [pd], legged_gym's A1 gains), no
  control clipping (all targets lie inside the joint ranges), force clipped
  to the URDF effort limit, +-33.5 N.m (forcerange).
* Initial state: base at 0.302 m, identity orientation, zero velocities,
  joints at robots/a1.toml [stand.joint_angles]; all envs identical.

Where pronk and MuJoCo differ (MuJoCo defaults kept unless the workload
needs otherwise):
* Contact and limit model: MuJoCo's soft constraints (solref 0.02 s time
  constant / damping ratio 1, solimp 0.9 0.95 0.001, margin 0, impratio 1)
  solved by the Newton solver (100 iterations max, tolerance 1e-8, 50 line-
  search iterations, warm start on) over a pyramidal friction cone (condim 3,
  4 pyramid edges per contact). pronk solves velocity-level soft constraints
  (50 Hz natural frequency, damping ratio 5, 1 cm speculative margin, 0.02 rad
  joint-limit margin) with 12 projected Gauss-Seidel sweeps over a circular
  (elliptic-like) Coulomb cone.
* Integrator: MuJoCo's default semi-implicit Euler (implicit only in joint
  damping, so the actuator's kd acts explicitly); pronk treats the PD's
  velocity term implicitly. At kd = 0.5 and 5 ms both are stable.
* Motor: pronk's a1.toml adds a DC-motor torque-speed cap
  (|tau| <= 33.5 (1 - qd sign(tau) / 21 rad/s)); MuJoCo here clips only at the
  effort limit (not easily expressed with a position actuator). In a 16-env,
  1 s check of this workload the PD torque peaked at 15 N.m and at 80 % of
  the DC-motor cap, so neither cap bound there.
* Precision: MuJoCo in float64, pronk in float32.
* Output: `rollout` writes the full physics state of every env after every
  physics step (time, qpos, qvel) into a preallocated array; pronk's bench
  keeps only the current state. This is counted in MuJoCo's time.
* Sleeping (MuJoCo's sleep feature) stays off, the default.
"""

import argparse
import json
import math
import os
import statistics
import sys
import time
import tomllib
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
from mujoco import rollout

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDF = os.path.join(ROOT, "robots", "a1.urdf")
DEFAULTS = os.path.join(ROOT, "robots", "a1.toml")

DT = 0.005  # s, physics step (pronk SimParams::default)
DECIMATION = 4  # physics steps per policy step
TARGET_NOISE = 0.25  # rad, half-width of the uniform targets (pronk bench)
FRICTION = 1.0  # pronk bench: EnvParams::uniform(n, 1.0)
SEED = 0


def floats(text, default="0 0 0"):
    return np.array([float(x) for x in (text or default).split()])


def rpy_quat(rpy):
    """URDF rpy (fixed axes X, then Y, then Z) as a MuJoCo quaternion (w x y z)."""
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, np.asarray(rpy, dtype=float), "XYZ")
    return quat


def add_inertial(body, link):
    """Copy a URDF <inertial> onto an MjSpec body, rotated into the link frame."""
    inertial = link.find("inertial")
    origin = inertial.find("origin")
    xyz = floats(origin.get("xyz") if origin is not None else None)
    rpy = floats(origin.get("rpy") if origin is not None else None)
    i = inertial.find("inertia").attrib
    tensor = np.array(
        [
            [float(i["ixx"]), float(i["ixy"]), float(i["ixz"])],
            [float(i["ixy"]), float(i["iyy"]), float(i["iyz"])],
            [float(i["ixz"]), float(i["iyz"]), float(i["izz"])],
        ]
    )
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, rpy_quat(rpy))
    rot = rot.reshape(3, 3)
    tensor = rot @ tensor @ rot.T  # inertia about the CoM, link-frame axes
    body.explicitinertial = True
    body.mass = float(inertial.find("mass").get("value"))
    body.ipos = xyz
    # MJCF fullinertia order: ixx iyy izz ixy ixz iyz.
    body.fullinertia = [
        tensor[0, 0], tensor[1, 1], tensor[2, 2],
        tensor[0, 1], tensor[0, 2], tensor[1, 2],
    ]


def add_sphere(body, name, radius, pos=(0.0, 0.0, 0.0)):
    geom = body.add_geom()
    geom.name = name
    geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
    geom.size = [radius, 0.0, 0.0]
    geom.pos = list(pos)
    geom.friction = [FRICTION, 0.005, 0.0001]
    geom.contype = 1  # collides with the ground only: no sphere has conaffinity
    geom.conaffinity = 0


def build_model(defaults, torque_actuators=False):
    """A1 from the URDF with pronk's contact spheres, PD actuators and ground.

    With `torque_actuators` the actuators are motors (ctrl = joint torque in
    N.m, clipped to the effort limit) and the caller computes the PD torque,
    as benches/mujoco_policy_replay.py does with pronk's motor model.
    """
    robot = ET.parse(URDF).getroot()
    links = {link.get("name"): link for link in robot.findall("link")}
    joints = robot.findall("joint")
    children = {j.find("child").get("link") for j in joints}
    (root,) = [name for name in links if name not in children]
    contact = defaults["contact"]

    spec = mujoco.MjSpec()
    spec.modelname = "a1_pronk_bench"
    spec.compiler.degree = False  # URDF limits are radians
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.fusestatic = True  # fixed foot links merge into the calves, as in pronk
    spec.option.timestep = DT

    ground = spec.worldbody.add_geom()
    ground.name = "ground"
    ground.type = mujoco.mjtGeom.mjGEOM_PLANE
    ground.size = [0.0, 0.0, 1.0]  # infinite plane
    ground.friction = [FRICTION, 0.005, 0.0001]
    ground.contype = 0
    ground.conaffinity = 1

    base = spec.worldbody.add_body()
    base.name = root
    base.add_freejoint()
    add_inertial(base, links[root])
    # pronk: base sphere at the base body's centre of mass.
    add_sphere(base, "base_sphere", contact["base_radius"], base.ipos)

    bodies = {root: base}
    hinges = []
    pending = list(joints)
    while pending:  # add each joint once its parent body exists
        if not any(j.find("parent").get("link") in bodies for j in pending):
            raise SystemExit(f"{URDF}: joints not connected to {root!r}")
        for joint in list(pending):
            parent = joint.find("parent").get("link")
            if parent not in bodies:
                continue
            pending.remove(joint)
            child = joint.find("child").get("link")
            origin = joint.find("origin")
            body = bodies[parent].add_body()
            body.name = child
            body.pos = floats(origin.get("xyz") if origin is not None else None)
            body.quat = rpy_quat(floats(origin.get("rpy") if origin is not None else None))
            add_inertial(body, links[child])
            bodies[child] = body
            kind = joint.get("type")
            if kind == "fixed":
                continue
            if kind != "revolute":
                raise SystemExit(f"{URDF}: joint type {kind!r} not handled")
            limit = joint.find("limit")
            dynamics = joint.find("dynamics")
            hinge = body.add_joint()
            hinge.name = joint.get("name")
            hinge.type = mujoco.mjtJoint.mjJNT_HINGE
            hinge.axis = floats(joint.find("axis").get("xyz"))
            hinge.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            hinge.range = [float(limit.get("lower")), float(limit.get("upper"))]
            damping = float(dynamics.get("damping", 0.0)) if dynamics is not None else 0.0
            hinge.damping = [damping, 0.0, 0.0]  # MuJoCo 4: polynomial a v + b v^2 + c v^3
            hinge.armature = defaults["pd"].get("armature", 0.0)
            hinges.append((hinge.name, float(limit.get("effort"))))

    # pronk's contacts: a sphere at each foot link origin (the URDF's foot
    # collision sphere, 0.02 m) and a knee sphere at the origin of the body
    # the foot is fixed to (the calf).
    for joint in joints:
        child = joint.find("child").get("link")
        if "foot" in child.lower():
            calf = joint.find("parent").get("link")
            add_sphere(bodies[child], f"{child}_sphere", contact["foot_radius"])
            add_sphere(bodies[calf], f"{calf}_knee_sphere", contact["knee_radius"])

    for name, effort in hinges:
        act = spec.add_actuator()
        act.name = name
        act.target = name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        if torque_actuators:
            act.set_to_motor()
        else:
            act.set_to_position(kp=defaults["pd"]["kp"], kv=defaults["pd"]["kd"])
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-effort, effort]

    model = spec.compile()
    return model, [name for name, _ in hinges]


def standing(model, defaults, joint_names):
    """Full-physics state of the standing pose, and the standing targets."""
    data = mujoco.MjData(model)
    data.qpos[:3] = [0.0, 0.0, defaults["stand"]["base_height"]]
    data.qpos[3:7] = [1.0, 0.0, 0.0, 0.0]
    angles = defaults["stand"]["joint_angles"]
    for name in joint_names:
        data.joint(name).qpos[0] = angles[name]
    stand_ctrl = np.array([angles[name] for name in joint_names])
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return state, stand_ctrl


def base_height(model, states):
    """Base z of full-physics states (the state is time, then qpos, ...)."""
    qpos0 = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_TIME)
    return states[..., qpos0 + 2]


def sanity_check(model, pool, datas, state0, stand_ctrl):
    """1 s with the standing targets, no noise: does the robot stand on its feet?"""
    nstep = round(1.0 / DT)
    ctrl = np.tile(stand_ctrl, (1, nstep, 1))
    states, _ = pool.rollout(model, datas, state0[None], ctrl)
    z = base_height(model, states[0])
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, states[0, -1], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    mujoco.mj_forward(model, data)
    touching = sorted(
        {model.geom(g).name for c in data.contact[: data.ncon] for g in c.geom} - {"ground"}
    )
    ok = bool(z[-1] > 0.2 and data.ncon > 0)
    print(
        f"sanity check (standing targets, no noise, 1 s): base height {z[-1]:.3f} m at 1 s "
        f"(min {z.min():.3f}), {data.ncon} contacts on "
        f"{', '.join(touching) or 'nothing'}: "
        f"{'stands' if ok else 'DOES NOT STAND'}"
    )
    return {"base_height_1s": float(z[-1]), "min_base_height": float(z.min()),
            "contacts": int(data.ncon), "stands": ok}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--envs", type=int, default=4096, help="parallel envs (default 4096)")
    parser.add_argument("--seconds", type=float, default=1.0, help="simulated seconds per env (default 1)")
    parser.add_argument("--threads", type=int, default=2, help="rollout thread pool size (default 2)")
    parser.add_argument("--repeats", type=int, default=3, help="timed rollouts, median reported (default 3)")
    parser.add_argument("--json", metavar="PATH", help="write the results here (must not exist)")
    args = parser.parse_args()
    if args.envs < 1 or args.threads < 1 or args.repeats < 1:
        parser.error("--envs, --threads and --repeats must be at least 1")
    if not (math.isfinite(args.seconds) and args.seconds > 0):
        parser.error("--seconds must be positive")
    if args.json and os.path.exists(args.json):
        print(f"error: --json {args.json}: file exists, refusing to overwrite it", file=sys.stderr)
        sys.exit(2)

    with open(DEFAULTS, "rb") as f:
        defaults = tomllib.load(f)
    model, joint_names = build_model(defaults)
    mass = float(model.body_mass.sum())
    assert abs(mass - 12.453) < 1e-3, f"total mass {mass} kg, URDF sums to 12.453 kg"
    state0, stand_ctrl = standing(model, defaults, joint_names)

    policy_steps = max(1, round(args.seconds / (DT * DECIMATION)))
    nstep = policy_steps * DECIMATION
    opt = model.opt
    settings = {
        "integrator": mujoco.mjtIntegrator(opt.integrator).name,
        "solver": mujoco.mjtSolver(opt.solver).name,
        "iterations": int(opt.iterations),
        "ls_iterations": int(opt.ls_iterations),
        "tolerance": float(opt.tolerance),
        "cone": mujoco.mjtCone(opt.cone).name,
        "impratio": float(opt.impratio),
        "solref": model.geom_solref[0].tolist(),
        "solimp": model.geom_solimp[0].tolist(),
        "kp": float(model.actuator_gainprm[0, 0]), "kd": float(-model.actuator_biasprm[0, 2]),
        "timestep": float(opt.timestep),
        "decimation": DECIMATION,
        "nq": int(model.nq), "nv": int(model.nv), "nu": int(model.nu),
        "nbody": int(model.nbody), "ngeom": int(model.ngeom),
        "total_mass": mass,
    }
    print(f"MuJoCo {mujoco.__version__}, rollout.Rollout(nthread={args.threads}), "
          f"{args.envs} envs, {args.seconds:g} s = {policy_steps} policy steps x {DECIMATION} "
          f"physics steps of {DT * 1000:g} ms")
    print("model: " + ", ".join(
        f"{k} {v}" for k, v in settings.items() if k not in ("timestep", "decimation")))

    datas = [mujoco.MjData(model) for _ in range(args.threads)]
    with rollout.Rollout(nthread=args.threads) as pool:
        check = sanity_check(model, pool, datas, state0, stand_ctrl)

        # Targets: new uniform draws every policy step, held for DECIMATION steps.
        rng = np.random.default_rng(SEED)
        noise = rng.uniform(-TARGET_NOISE, TARGET_NOISE, (args.envs, policy_steps, model.nu))
        ctrl = np.repeat(stand_ctrl + noise, DECIMATION, axis=1)
        init = np.tile(state0, (args.envs, 1))
        states = np.empty((args.envs, nstep, state0.size))

        pool.rollout(model, datas, init, ctrl, state=states)  # warm-up, not timed
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            pool.rollout(model, datas, init, ctrl, state=states)
            times.append(time.perf_counter() - t0)

    wall = statistics.median(times)
    env_steps = policy_steps * args.envs / wall
    z_end = base_height(model, states[:, -1])
    finite = int(np.isfinite(states[:, -1]).all(axis=1).sum())
    print(f"timed runs (s): {', '.join(f'{t:.3f}' for t in times)}; median {wall:.3f} s")
    print(f"env-steps/s {env_steps:.0f}   physics-steps/s {env_steps * DECIMATION:.0f}   "
          f"mean base height at the end {np.nanmean(z_end):.3f} m   "
          f"finite envs {finite}/{args.envs}")

    if args.json:
        result = {
            "mujoco": mujoco.__version__, "threads": args.threads, "envs": args.envs,
            "seconds": args.seconds, "policy_steps": policy_steps, "physics_steps": nstep,
            "target_noise": TARGET_NOISE, "friction": FRICTION, "kp": defaults["pd"]["kp"], "kd": defaults["pd"]["kd"],
            "repeats_s": times, "median_s": wall,
            "env_steps_per_s": env_steps, "physics_steps_per_s": env_steps * DECIMATION,
            "mean_base_height": float(np.nanmean(z_end)), "finite_envs": finite,
            "sanity_check": check, "model": settings,
        }
        with open(args.json, "x") as f:
            json.dump(result, f, indent=2)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
