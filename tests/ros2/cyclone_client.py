"""A ROS 2 client of the twin written against another DDS implementation (Cyclone DDS, from PyPI).

With no ROS installed it joins the twin's domain, reads /clock, /joint_states, /tf,
/robot_description and /ground_truth/odom under their standard type names, sends a malformed, a
wrongly typed and a non-finite /cmd_vel, then drives the rover with /cmd_vel at a set speed, and prints one JSON
object of what it saw. tests/links/ros2_face.rs runs it against `mammoth serve --ros2`.

Then it takes the hips with joint goals on /hip_position_controller/commands, and stops sending
them, for the managers' watchdog to stop the rover. It reads /imu, /odom, /actuator_power,
/battery_state and (when the twin has its camera) /camera/depth/points once each.

Usage: cyclone_client.py DOMAIN_ID SPEED_M_S DRIVE_S
       cyclone_client.py DOMAIN_ID plan WATCH_S [PLAN_WAIT_S]: read the plan being followed
       (/plan, latched; waiting PLAN_WAIT_S for it, 30 by default)
       and how far the true body moves along it in WATCH_S of wall time, sending no command.
"""

import json
import math
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

import ros2_types as m

# What rmw_cyclonedds_cpp uses: XCDR1 on the wire, ROS 2's default reliable profile.
RELIABLE = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.History.KeepLast(10),
    Policy.DataRepresentation(use_cdrv0_representation=True),
)
LATCHED = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(1),
    Policy.DataRepresentation(use_cdrv0_representation=True),
)


def wait_for(reader, seconds, accept=lambda s: True):
    """The first sample `accept` takes within `seconds`, or None."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        for s in reader.take(N=100):
            if accept(s):
                return s
        time.sleep(0.01)
    return None


def latest(reader, seconds):
    """The newest sample within `seconds` of waiting (at least one look)."""
    found = wait_for(reader, seconds)
    while found is not None:
        more = reader.take(N=100)
        if not more:
            break
        found = more[-1]
    return found


def watch_plan(dp, reader, watch_s, plan_wait_s):
    """The /plan sample and the true body's travel while the twin follows it."""
    plan = reader("/plan", m.Path, LATCHED)
    truth = reader("/ground_truth/odom", m.Odometry)
    out = {}
    p = wait_for(plan, plan_wait_s)
    if p is not None:
        first, last = p.poses[0].pose.position, p.poses[-1].pose.position
        out["plan"] = [p.header.frame_id, len(p.poses), [first.x, first.y], [last.x, last.y]]
    t0 = wait_for(truth, 10.0)
    time.sleep(watch_s)
    t1 = latest(truth, 1.0)
    if t0 is not None and t1 is not None:
        a, b = t0.pose.pose.position, t1.pose.pose.position
        out["moved_x_m"] = b.x - a.x
    print(json.dumps(out))


def main():
    domain = int(sys.argv[1])
    dp = DomainParticipant(domain)

    def reader(name, kind, qos=RELIABLE):
        return DataReader(dp, Topic(dp, "rt" + name, kind), qos=qos)

    if sys.argv[2] == "plan":
        wait = float(sys.argv[4]) if len(sys.argv) > 4 else 30.0
        watch_plan(dp, reader, float(sys.argv[3]), wait)
        return
    speed, drive_s = float(sys.argv[2]), float(sys.argv[3])

    clock = reader("/clock", m.Clock)
    joints = reader("/joint_states", m.JointState)
    tf = reader("/tf", m.TFMessage)
    truth = reader("/ground_truth/odom", m.Odometry)
    description = reader("/robot_description", m.String, LATCHED)
    imu = reader("/imu", m.Imu)
    odom = reader("/odom", m.Odometry)
    power = reader("/actuator_power", m.Float64MultiArray)
    battery = reader("/battery_state", m.BatteryState)
    cloud = reader("/camera/depth/points", m.PointCloud2)
    terrain_map = reader("/terrain_map", m.PointCloud2)
    cmd_vel = DataWriter(dp, Topic(dp, "rt/cmd_vel", m.Twist), qos=RELIABLE)
    hips = DataWriter(
        dp, Topic(dp, "rt/hip_position_controller/commands", m.Float64MultiArray), qos=RELIABLE
    )
    bad_cmd_vel = DataWriter(dp, Topic(dp, "rt/cmd_vel", m.TwistAsString), qos=RELIABLE)
    # A wrongly typed publisher on the same topic (a second participant: one may not hold two
    # types under one topic name).
    other = DomainParticipant(domain)
    string_cmd_vel = DataWriter(other, Topic(other, "rt/cmd_vel", m.String), qos=RELIABLE)

    out = {}
    c0 = wait_for(clock, 30.0)
    out["clock_seen"] = c0 is not None
    if c0 is None:
        print(json.dumps(out))
        return
    js = wait_for(joints, 10.0)
    out["joint_names"] = list(js.name) if js else []
    out["joint_positions"] = list(js.position) if js else []
    # odom -> body joins /tf once the controller has its first estimate (after its first
    # complete sensor frame), so early messages may lack it: wait for one that has it, and
    # report every frame seen on the way.
    frames = set()

    def with_estimate(s):
        frames.update(x.child_frame_id for x in s.transforms)
        return "body" in frames

    wait_for(tf, 10.0, with_estimate)
    out["tf_frames"] = sorted(frames)
    d = wait_for(description, 10.0)
    out["robot_description_chars"] = len(d.data) if d else 0

    # Simulated time runs at the twin's speed factor.
    c1 = latest(clock, 1.0)
    w0 = time.monotonic()
    time.sleep(1.0)
    c2 = latest(clock, 1.0)
    sim = lambda c: c.clock.sec + c.clock.nanosec * 1e-9
    out["clock_rate"] = (sim(c2) - sim(c1)) / (time.monotonic() - w0 + 1e-9)

    i = wait_for(imu, 5.0)
    out["imu"] = [i.header.frame_id, i.linear_acceleration.z] if i else None
    o = wait_for(odom, 5.0)
    out["odom_frames"] = [o.header.frame_id, o.child_frame_id] if o else None
    p = wait_for(power, 5.0)
    out["power"] = [[d.label for d in p.layout.dim], len(p.data)] if p else None
    b = wait_for(battery, 5.0)
    out["battery_voltage"] = b.voltage if b else None
    pc = wait_for(cloud, 5.0)
    out["cloud"] = [pc.header.frame_id, pc.width, pc.point_step, len(pc.data)] if pc else None
    tm = wait_for(terrain_map, 5.0, lambda c: c.width > 0)
    out["terrain_map"] = [tm.header.frame_id, tm.width] if tm else None

    # Let the rover settle on its wheels after the start.
    wait_for(clock, 10.0, lambda c: sim(c) >= 4.0)

    # A malformed twist (a string where six doubles belong), a std_msgs/String and a non-finite
    # twist: refused or never delivered, the rover stays where it is.
    start = latest(truth, 5.0)
    for _ in range(10):
        bad_cmd_vel.write(m.TwistAsString(data="not a twist"))
        string_cmd_vel.write(m.String(data="forwards"))
        cmd_vel.write(m.Twist(m.Vector3(math.nan, 0.0, 0.0), m.Vector3(0.0, 0.0, 0.0)))
        time.sleep(0.05)
    time.sleep(1.0)
    after_bad = latest(truth, 2.0)
    out["moved_after_bad_m"] = math.dist(
        (start.pose.pose.position.x, start.pose.pose.position.y),
        (after_bad.pose.pose.position.x, after_bad.pose.pose.position.y),
    )

    # Drive at `speed` along the body's x, at 20 Hz, and measure the truth's speed over the
    # second half (the first half accelerates and turns the ankles).
    end = time.monotonic() + drive_s
    half = None
    while time.monotonic() < end:
        cmd_vel.write(m.Twist(m.Vector3(speed, 0.0, 0.0), m.Vector3(0.0, 0.0, 0.0)))
        if half is None and time.monotonic() > end - drive_s / 2:
            half = latest(truth, 1.0)
        time.sleep(0.05)
    last = latest(truth, 1.0)
    dt = (last.header.stamp.sec + last.header.stamp.nanosec * 1e-9) - (
        half.header.stamp.sec + half.header.stamp.nanosec * 1e-9
    )
    dx = last.pose.pose.position.x - half.pose.pose.position.x
    dy = last.pose.pose.position.y - half.pose.pose.position.y
    out["driven_speed_m_s"] = math.hypot(dx, dy) / dt if dt > 0 else 0.0
    out["drive_sim_s"] = dt

    # Joint goals for the hips, at 10 Hz for 3 s; then silence.
    goal = [0.1, -0.1, 0.1, -0.1]
    end = time.monotonic() + 3.0
    while time.monotonic() < end:
        hips.write(m.Float64MultiArray(m.MultiArrayLayout([], 0), goal))
        time.sleep(0.1)
    js = latest(joints, 1.0)
    out["hips_after_goals"] = [js.position[js.name.index(f"leg{k}_hip")] for k in range(1, 5)]
    time.sleep(1.5)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
