#!/usr/bin/python3
"""Read benchmark JSON lines (liggghts_bench.sh / yade_bench.sh) on stdin; print one JSON line
per (code, particles, steps, threads) with the median wall_s and particle_steps_per_s and all
individual values, e.g.
  for i in 1 2 3; do bench/peers/liggghts_bench.sh P.txt 20000; done | bench/peers/median.py
"""
import json
import statistics
import sys

groups = {}
for line in sys.stdin:
    line = line.strip()
    if not line.startswith("{"):
        continue
    d = json.loads(line)
    key = (d["code"], d["particles"], d["steps"], d.get("ranks", d.get("threads", 1)))
    groups.setdefault(key, []).append(d)
for (code, n, steps, threads), runs in groups.items():
    w = [r["wall_s"] for r in runs]
    print(json.dumps({"code": code, "particles": n, "steps": steps, "threads": threads, "runs": len(runs),
                      "median_wall_s": statistics.median(w),
                      "median_particle_steps_per_s": n * steps / statistics.median(w),
                      "wall_s": w, "contacts": runs[-1].get("contacts"),
                      "cpu_s": [r.get("process_cpu_s", r.get("loop_cpu_s")) for r in runs]}))
