"""Simulator start-up CPU per seed crane: the model derived by sympy in the process (CRANE_SIM_MODEL_CACHE=off)
against the model read back from crane_sim.model_cache — what every sim_node start pays.

Run: ./crane shell -c "python benchmarks/bench_sim_startup.py [--cranes hoang_lab industrial_overhead_5t]"
Each figure is the CPU time of a fresh process (import, CraneSimulator construction, 50 control steps at 20 ms),
median of --repeats. The compiled backend's shared library is built once beforehand (not part of either figure).
Prints figures; never fails on timing.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

CODE = """
import json, sys, time
t0 = time.process_time()
from crane_sim.simulator import CraneSimulator, SimConfig
t1 = time.process_time()
s = CraneSimulator(SimConfig(crane=sys.argv[1], control_period=0.02))
t2 = time.process_time()
for _ in range(50):
    s.step()
t3 = time.process_time()
print(json.dumps({"import": t1 - t0, "construct": t2 - t1, "steps": t3 - t2, "sympy": "sympy" in sys.modules}))
"""


def run(crane: str, env: dict) -> dict:
    out = subprocess.run([sys.executable, "-c", CODE, crane], env=env, capture_output=True, text=True, timeout=600,
                         check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cranes", nargs="+", default=["hoang_lab", "industrial_overhead_5t", "ornl_overhead"])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as cache:
        base = dict(os.environ, CRANE_SIM_CACHE=cache)
        for crane in args.cranes:
            run(crane, base)  # builds the shared library and stores the model
            rows = {}
            for label, extra in (("derived", {"CRANE_SIM_MODEL_CACHE": "off"}), ("cached", {})):
                r = [run(crane, dict(base, **extra)) for _ in range(args.repeats)]
                rows[label] = {k: statistics.median(x[k] for x in r) for k in ("import", "construct", "steps")}
                rows[label]["sympy"] = r[-1]["sympy"]
            for label, v in rows.items():
                total = v["import"] + v["construct"] + v["steps"]
                print(f"{crane:24s} {label:8s} import {v['import']:.2f} s  construct {v['construct']:.2f} s  "
                      f"50 steps {v['steps']:.2f} s  total {total:.2f} s CPU  (sympy imported: {v['sympy']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
