#!/usr/bin/env python3
"""Rewrites tests/data/expected-plans.json from the current planner (`manikin plan --json`).

tests/test_examples.cpp plans every run listed there and compares it with the stored outcome.
Run this only when a change of the planner's answers is intended (and say why in the commit):

    python3 scripts/expected-plans.py build/bin/manikin "why the answers changed"

Each run keeps its label, file, optional step and planner, and whether it needs ../shared/data;
its outcome fields are planned again.
"""
import json
import pathlib
import subprocess
import sys
import tempfile


def main() -> int:
    root = pathlib.Path(__file__).resolve().parent.parent
    binary, about = sys.argv[1], sys.argv[2]
    path = root / "tests" / "data" / "expected-plans.json"
    data = json.loads(path.read_text())
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for run in data["runs"]:
            cmd = [binary, "plan", str(root / run["file"]), "--json", "--out", tmp]
            if "step" in run:
                cmd += ["--step", repr(run["step"])]
            if "planner" in run:
                cmd += ["--planner", run["planner"]]
            r = json.loads(subprocess.run(cmd, check=False, capture_output=True, text=True, cwd=root).stdout)
            keep = {k: run[k] for k in ("label", "file", "step", "planner") if k in run}
            keep.update({
                "status": r["status"],
                "planner_used": r["planner"],
                "iterations": r["iterations"],
                "final_distance": r["final_distance"],
                "final_angle": r["final_angle"],
                "final_step": r["step"],
                "collision_free": r["collision_free"],
                "waypoints": len(r["path"]),
                "final_posture": r["path"][-1],
                "stalls": [{k: s[k] for k in ("iteration", "kind", "intervention", "source", "applied")}
                           for s in r["stalls"]],
                "tasks": [{"status": t["status"] if t["attempted"] else "not_attempted",
                           "iterations": t["iterations"], "final_distance": t["final_distance"]}
                          for t in r["tasks"]],
                "needs_shared_data": run["needs_shared_data"],
            })
            out.append(keep)
            print(f'{run["label"]:32s} {r["status"]:8s} {r["iterations"]:6d} it  {100 * r["final_distance"]:.3f} cm')
    data["about"] = about
    data["runs"] = out
    tmp_path = path.with_suffix(".json.tmp")
    tmp_path.write_text(json.dumps(data, indent=1) + "\n")
    tmp_path.replace(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
