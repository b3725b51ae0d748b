#!/usr/bin/env python3
"""The twin against a MuJoCo peer built from the same URDF, timed in the same minutes.

The peer is MuJoCo (the `mujoco` PyPI package) loading urdf/mammoth.urdf with:
  - a free root joint and a plane floor of friction 0.8;
  - each parallelogram's lower-thigh joint held to -1 x its thigh by a joint equality (MuJoCo's
    URDF import makes one of each <mimic>);
  - per joint, the twin's gear-train armature, viscous damping and dry friction
    (src/twin/actuators/dxl_pro.rs: H54 on the hips, L54 on the steering ankles and wheels);
  - servos equal to the twin's at rest: position servos kp = position_p x velocity_p and
    kv = velocity_p (src/twin/digital_twin.rs default_gains), the ballscrew's thigh spring and
    damper (THIGH_STIFFNESS, THIGH_DAMPING), velocity servos on the wheels, each limited to the
    servo's peak torque;
  - 2 ms steps, implicitfast, one thread, steps taken in chunks inside C (mj_step's nstep).
It stands at 0.7 m with hips at 0 (scenarios/stand.toml) and drives with every wheel at
22.1 RPM (scenarios/drive_highway.toml). The twin runs those two scenarios with `mammoth run`.
Runs alternate (twin stand, peer stand, twin drive, peer drive, ...) and medians are printed,
with the peer's body height, distance and speed beside the twin's so that the physics can be
compared too, then the twin-to-peer ratios: the ratio of the medians, and the median of the
rounds' ratios (each twin run against the peer run right after it).

Usage: benches/peers/mujoco_peer.py [--mammoth target/release/mammoth] [--rounds 5]
Needs: python3 -m pip install mujoco (4.1 was used for BENCHMARKS.md).
"""

import argparse
import json
import math
import statistics
import subprocess
import time
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DT = 0.002
START_HEIGHT = 0.7
WHEEL_RADIUS = 0.1
DRIVE_RATE = 22.1 * 2.0 * math.pi / 60.0  # rad/s
# Gear train (armature kg m^2, dry friction N m, damping N m s/rad) and peak torque (N m).
H54 = dict(armature=0.40, frictionloss=1.5, damping=0.5, peak=65.0)
L54 = dict(armature=0.15, frictionloss=0.6, damping=0.1, peak=24.0)
# Servo gains: (position_p 1/s, velocity_p N m s/rad).
GAINS = {"hip": (6.0, 40.0), "steer": (10.0, 8.0), "wheel": (0.0, 10.0)}
THIGH_STIFFNESS = 2.0e5  # N m/rad
THIGH_DAMPING = 1.5e3  # N m s/rad
LEGS = range(1, 5)


def build() -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(str(ROOT / "urdf" / "mammoth.urdf"))
    spec.option.timestep = DT
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    body = spec.body("body")
    body.add_freejoint()
    body.pos = [0.0, 0.0, START_HEIGHT]
    spec.worldbody.add_geom(
        type=mujoco.mjtGeom.mjGEOM_PLANE, size=[50, 50, 0.1], friction=[0.8, 0.005, 0.0001]
    )
    for leg in LEGS:
        for part, gear in (("hip", H54), ("steer", L54), ("wheel", L54)):
            j = spec.joint(f"leg{leg}_{part}")
            j.armature = gear["armature"]
            j.frictionloss = gear["frictionloss"]
            j.damping = [gear["damping"], 0.0, 0.0]  # MuJoCo 4: linear term first
            pos_p, vel_p = GAINS[part]
            if part == "wheel":
                act = spec.add_actuator(name=f"leg{leg}_{part}", target=j.name)
                act.set_to_velocity(kv=vel_p)
            else:
                act = spec.add_actuator(name=f"leg{leg}_{part}", target=j.name)
                act.set_to_position(kp=pos_p * vel_p, kv=vel_p)
            act.trntype = mujoco.mjtTrn.mjTRN_JOINT
            act.forcelimited = True
            act.forcerange = [-gear["peak"], gear["peak"]]
        thigh = spec.add_actuator(name=f"leg{leg}_thigh", target=f"leg{leg}_thigh")
        thigh.trntype = mujoco.mjtTrn.mjTRN_JOINT
        thigh.set_to_position(kp=THIGH_STIFFNESS, kv=THIGH_DAMPING)
    return spec.compile()


def joint_qpos(model, name):
    return model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)]


def start(model) -> tuple:
    """Data at the stand's start: hips 0, each thigh solved (bisection on the kinematics) to put
    its wheel on the floor, every servo holding there."""
    data = mujoco.MjData(model)
    lo, hi = -0.4, 1.1

    def wheel_z(q):
        for leg in LEGS:
            data.qpos[joint_qpos(model, f"leg{leg}_thigh")] = q
            data.qpos[joint_qpos(model, f"leg{leg}_lower_thigh")] = -q
        mujoco.mj_kinematics(model, data)
        return data.xpos[model.body("leg1_wheel").id][2] - WHEEL_RADIUS

    lo_above = wheel_z(lo) > 0.0  # lo moves only to points on the same side
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if (wheel_z(mid) > 0.0) == lo_above:
            lo = mid
        else:
            hi = mid
    q = 0.5 * (lo + hi)
    wheel_z(q)
    for leg in LEGS:
        data.ctrl[model.actuator(f"leg{leg}_thigh").id] = q
    mujoco.mj_forward(model, data)
    return data


def steer_to_drive(model, data):
    """Turn each ankle so that its wheel, spun positively, rolls along +x (the twin's
    drive_highway does the same through eq. 4.23): the rolling direction of a wheel of spin axis
    a is a x z."""
    for leg in LEGS:
        adr = joint_qpos(model, f"leg{leg}_steer")
        wheel = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"leg{leg}_wheel")
        best = (-2.0, 0.0)
        for phi in np.radians(np.arange(-180.0, 180.0, 0.25)):
            data.qpos[adr] = phi
            mujoco.mj_kinematics(model, data)
            roll = np.cross(data.xaxis[wheel], [0.0, 0.0, 1.0])
            best = max(best, (roll[0] / np.linalg.norm(roll), phi))
        data.qpos[adr] = best[1]
        data.ctrl[model.actuator(f"leg{leg}_steer").id] = best[1]
        data.ctrl[model.actuator(f"leg{leg}_wheel").id] = DRIVE_RATE
    mujoco.mj_forward(model, data)


def run_peer(model, seconds: float, drive: bool) -> dict:
    data = start(model)
    if drive:
        steer_to_drive(model, data)
    steps = int(round(seconds / DT))
    x0 = data.qpos[:3].copy()
    chunk = 500
    begin = time.perf_counter()
    done = 0
    while done < steps:
        n = min(chunk, steps - done)
        mujoco.mj_step(model, data, nstep=n)
        done += n
    wall = time.perf_counter() - begin
    moved = data.qpos[:3] - x0
    return {
        "rtf": seconds / wall,
        "height_m": float(data.qpos[2]),
        "distance_m": float(np.linalg.norm(moved[:2])),
        "speed_mps": float(np.linalg.norm(moved[:2]) / seconds),
    }


def run_twin(mammoth: str, scenario: str) -> dict:
    out = subprocess.run(
        [mammoth, "run", str(ROOT / "scenarios" / scenario), "--json", "-"],
        check=False,
        capture_output=True,
        text=True,
    )
    result = json.loads(out.stdout)
    m = result["metrics"]
    return {
        "rtf": result["real_time_factor"],
        "seconds": result["sim_time_s"],
        "height_m": m["final_pose"]["z"],
        "distance_m": m["distance_m"],
        "speed_mps": m["body_speed_mean_mps"],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mammoth", default=str(ROOT / "target" / "release" / "mammoth"))
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    model = build()
    rows = {k: [] for k in ("peer stand", "twin stand", "peer drive", "twin drive")}
    for r in range(args.rounds):
        twin_stand = run_twin(args.mammoth, "stand.toml")
        rows["twin stand"].append(twin_stand)
        rows["peer stand"].append(run_peer(model, twin_stand["seconds"], drive=False))
        twin_drive = run_twin(args.mammoth, "drive_highway.toml")
        rows["twin drive"].append(twin_drive)
        rows["peer drive"].append(run_peer(model, twin_drive["seconds"], drive=True))
        print(
            f"round {r + 1}/{args.rounds}: "
            + ", ".join(f"{k} {v[-1]['rtf']:.1f}x" for k, v in rows.items()),
            flush=True,
        )
    med = {k: {f: statistics.median(x[f] for x in v) for f in ("rtf", "height_m", "distance_m", "speed_mps")}
           for k, v in rows.items()}
    print(f"\nmedians of {args.rounds} alternated rounds (MuJoCo {mujoco.__version__}):")
    print("| run | real-time factor | body height m | distance m | speed m/s |")
    print("|---|---|---|---|---|")
    for k, v in med.items():
        print(f"| {k} | {v['rtf']:.1f}x | {v['height_m']:.3f} | {v['distance_m']:.3f} | {v['speed_mps']:.4f} |")
    for what in ("stand", "drive"):
        ratio = med[f"twin {what}"]["rtf"] / med[f"peer {what}"]["rtf"]
        # Each twin run against the peer run right after it (two commands paired run by run):
        # the machine's drift between rounds cancels within a pair.
        paired = statistics.median(
            t["rtf"] / p["rtf"] for t, p in zip(rows[f"twin {what}"], rows[f"peer {what}"])
        )
        print(f"twin / MuJoCo, {what}: {ratio:.3f} (medians' ratio), {paired:.3f} (median of the rounds' ratios)")


if __name__ == "__main__":
    main()
