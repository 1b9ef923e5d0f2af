"""The office reach for a population, from Python (docs/python.md).

Notebook-style: each `# %%` is a cell (VS Code, Jupytext, Spyder run them one by one); as a
script it runs top to bottom:

    PYTHONPATH=build/python /usr/bin/python3 examples/python/office_population.py [out.png]
        [--percentiles 5,25,50,75,95] [--threads N]

It plans "take the mouse" (examples/office/mouse-female-p5.yaml) for women and men at the
stature percentiles given, each member planned as `manikin evaluate` plans the population
(the scenario's SOO with its scripted step refinements, then the automatic escape, then
RRT-Connect while it falls short), scores the end posture with RULA, and plots reached or
not, the final distance, the hand's path length and RULA against stature into a PNG (and the
numbers into a CSV beside it).
"""

# %% Setup: arguments, the package, matplotlib without a display
import argparse
import csv
import pathlib
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import manikin  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]
parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("png", nargs="?", default=str(REPO / "out" / "python" / "office-population.png"))
parser.add_argument("--percentiles", default="5,25,50,75,95", help="stature percentiles, comma separated")
parser.add_argument("--threads", type=int, default=0, help="planning threads (0: all cores)")
parser.add_argument("--scenario", default=str(REPO / "examples" / "office" / "mouse-female-p5.yaml"))
args, _ = parser.parse_known_args()  # known only: a Jupyter kernel passes arguments of its own
out_png = pathlib.Path(args.png)
out_png.parent.mkdir(parents=True, exist_ok=True)

# %% The scenario and the population
scenario = manikin.load_scenario(args.scenario)
percentiles = [float(p) for p in args.percentiles.split(",") if p.strip()]
members = manikin.population(("female", "male"), percentiles)
print(f"{scenario.name}: {scenario.tasks[0].name} at {np.round(scenario.tasks[0].target, 3)} m, "
      f"tolerance {scenario.tolerance * 100:.1f} cm, {len(members)} members")

# %% Plan every member (in parallel; the GIL is released while the C++ planners run)
t0 = time.perf_counter()
plans = manikin.plan_population(scenario, members, threads=args.threads)
print(f"planned in {time.perf_counter() - t0:.1f} s")

# %% Score each member's end posture with RULA (the scenario made for that member)
rows = []
for p in plans:
    member_scenario = manikin.scenario_for_member(scenario, p.member)
    end = p.plan.path[-1] if len(p.plan.path) else member_scenario.start
    rula = manikin.rula_from_posture(member_scenario, end)
    rows.append({
        "member": p.member,
        "sex": p.member.split()[0],
        "stature": p.stature,
        "reached": p.reached,
        "planner": p.planner,
        "final_distance": p.plan.final_distance,
        "path_length": p.plan.path_length,
        "stalls": p.plan.stall_count,
        "rula": rula["grand"],
        "verdict": p.plan.verdict.kind,
    })
    print(f"  {p.member:12s} {p.stature:.3f} m  {'reached' if p.reached else 'NOT reached':11s} "
          f"{p.plan.final_distance * 100:5.1f} cm  path {p.plan.path_length:.2f} m  RULA {rula['grand']}  ({p.planner})")

with open(out_png.with_suffix(".csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)

# %% Plot: reached or not, final distance, path length and RULA against stature
colours = {"female": "#c2185b", "male": "#1565c0"}
fig, axes = plt.subplots(2, 2, figsize=(11, 8), constrained_layout=True)
fig.suptitle(f"{scenario.name}: {scenario.description.rstrip('.')} - {len(rows)} members", fontsize=13)


def scatter(ax, key, scale, ylabel, title):
    for sex in ("female", "male"):
        pts = [r for r in rows if r["sex"] == sex]
        if not pts:
            continue
        x = [r["stature"] * 100 for r in pts]
        y = [r[key] * scale for r in pts]
        ax.plot(x, y, "-", color=colours[sex], alpha=0.35)
        for r, xi, yi in zip(pts, x, y):
            ax.plot(xi, yi, "o", ms=8, color=colours[sex], mfc=colours[sex] if r["reached"] else "white", mew=2)
    ax.set_xlabel("stature (cm)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)


# Reached: one bar per member, green when reached, red when not.
ax = axes[0, 0]
order = sorted(rows, key=lambda r: r["stature"])
ax.bar(range(len(order)), [1] * len(order), color=["#2e7d32" if r["reached"] else "#c62828" for r in order])
ax.set_xticks(range(len(order)))
ax.set_xticklabels([r["member"].replace("female", "F").replace("male", "M") for r in order], rotation=45, ha="right")
ax.set_yticks([])
ax.set_title(f"reached: {sum(r['reached'] for r in rows)} of {len(rows)} (green reached, red not)")
for i, r in enumerate(order):
    ax.text(i, 0.5, f"{r['stature'] * 100:.0f} cm, {r['planner']}, {r['stalls']} stalls"
            + ("" if r["reached"] else f"\n{r['verdict'].replace('_', ' ')}"),
            ha="center", va="center", color="white", fontsize=8, rotation=90)

scatter(axes[0, 1], "final_distance", 100, "final distance (cm)", "hand to the mouse at the end (filled: reached)")
axes[0, 1].axhline(scenario.tolerance * 100, color="grey", ls="--", lw=1)
top = max(scenario.tolerance, max(r["final_distance"] for r in rows)) * 100
axes[0, 1].set_ylim(0, top * 1.25)
axes[0, 1].text(0.01, scenario.tolerance * 100, " tolerance", transform=axes[0, 1].get_yaxis_transform(),
                va="bottom", ha="left", color="grey", fontsize=8)
scatter(axes[1, 0], "path_length", 100, "hand path length (cm)", "length of the hand's path")
scatter(axes[1, 1], "rula", 1, "RULA grand score", "RULA of the end posture")
axes[1, 1].set_ylim(0, 7.5)
axes[1, 1].set_yticks(range(1, 8))
handles = [plt.Line2D([], [], marker="o", ls="", color=c, mfc=c, ms=8, label=s) for s, c in colours.items()]
handles.append(plt.Line2D([], [], marker="o", ls="", color="grey", mfc="white", mew=2, ms=8, label="not reached"))
axes[0, 1].legend(handles=handles, loc="upper right", fontsize=8, ncol=3)
fig.savefig(out_png, dpi=110)
print(f"wrote {out_png} and {out_png.with_suffix('.csv')}")
