"""Benchmark: ``compare`` on a 10-minute run bag (1 kHz IMU and estimates, 50 Hz state/cmd/status).

    ./crane shell -c "python benchmarks/bench_bringup_compare.py [--minutes 10]"

Prints the bag size, the write time, and the time to load the run and compute every metric. Never fails on timing.
"""
import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from crane_bringup import bagio, msgdefs
from crane_bringup.run_metrics import metrics
from crane_bringup.runs import load_run


def write_bag(path: Path, minutes: float) -> int:
    T = msgdefs.typestore().types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Vec, Quat = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]

    def hdr(t):
        ns = int(round(t * 1e9))
        return Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="world")

    w = bagio.BagWriter(path, run_info={"run": "bench", "crane": "hoang_lab", "goal": 2.0, "start": 0.0,
                                        "move_start": 0.0, "plan_duration": 6.0})
    for name, typ in (("/crane/state_truth", "crane_msgs/msg/CraneState"), ("/crane/sway", "crane_msgs/msg/SwayEstimate"),
                      ("/crane/cmd", "crane_msgs/msg/AxisCommand"), ("/crane/hook/imu", "sensor_msgs/msg/Imu")):
        w.add_topic(name, typ)
    n = 0
    steps = int(minutes * 60 * 1000)
    omega = math.sqrt(9.81 / 1.2)
    for k in range(steps):
        t = k * 1e-3
        sway = 0.01 * math.sin(omega * t)
        imu = T["sensor_msgs/msg/Imu"](header=hdr(t), orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0),
                                       orientation_covariance=np.array([-1.0] + [0.0] * 8),
                                       angular_velocity=Vec(x=0.0, y=omega * 0.01, z=0.0),
                                       angular_velocity_covariance=np.zeros(9),
                                       linear_acceleration=Vec(x=0.0, y=0.0, z=9.81),
                                       linear_acceleration_covariance=np.zeros(9))
        w.write("/crane/hook/imu", msgdefs.serialize(imu, "sensor_msgs/msg/Imu"), k * 10**6)
        est = T["crane_msgs/msg/SwayEstimate"](header=hdr(t), sway_x=sway, sway_y=0.0, sway_x_rate=0.0,
                                              sway_y_rate=0.0, covariance=np.zeros(16), rope_length=1.2,
                                              natural_frequency=omega, valid=True, status="")
        w.write("/crane/sway", msgdefs.serialize(est, "crane_msgs/msg/SwayEstimate"), k * 10**6 + 1)
        n += 2
        if k % 20 == 0:
            st = T["crane_msgs/msg/CraneState"](
                header=hdr(t), trolley=min(2.0, t / 3), trolley_velocity=0.0, bridge=0.0, bridge_velocity=0.0,
                rope_length=1.2, rope_rate=0.0, sway_x=sway, sway_y=0.0, sway_x_rate=0.0, sway_y_rate=0.0,
                has_load_pendulum=False, load_sway_x=0.0, load_sway_y=0.0, load_sway_x_rate=0.0,
                load_sway_y_rate=0.0, twist=0.0, payload_mass=0.85)
            w.write("/crane/state_truth", msgdefs.serialize(st, "crane_msgs/msg/CraneState"), k * 10**6 + 2)
            cmd = T["crane_msgs/msg/AxisCommand"](header=hdr(t), mode=1, trolley=0.0, bridge=0.0, hoist=0.0)
            w.write("/crane/cmd", msgdefs.serialize(cmd, "crane_msgs/msg/AxisCommand"), k * 10**6 + 3)
            n += 2
    w.close()
    return n


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=10.0)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        bag = Path(d) / "bench"
        t0 = time.perf_counter()
        n = write_bag(bag, args.minutes)
        t_write = time.perf_counter() - t0
        size = bagio.mcap_file(bag).stat().st_size / 1e6
        t0 = time.perf_counter()
        run = load_run(bag)
        t_load = time.perf_counter() - t0
        t0 = time.perf_counter()
        m = metrics(run)
        t_metrics = time.perf_counter() - t0
    print(f"bag: {args.minutes:g} min, {n} messages, {size:.1f} MB (written in {t_write:.1f} s)")
    print(f"compare: load {t_load:.2f} s + metrics {t_metrics:.3f} s = {t_load + t_metrics:.2f} s "
          f"(estimator RMS {m['est_rms']:.3g} deg)")


if __name__ == "__main__":
    main()
