#!/usr/bin/env bash
# The main job: plans the design paper's cases (examples/paper/), the office, maintenance and
# kitchen examples, writes each run's result.json, trajectory.csv and path.svg; evaluates the
# office and maintenance examples ergonomically (report.html each); and writes a summary page
# (index.html) with the table, every picture and links to the reports.
set -uo pipefail
cli=${1:-build/bin/manikin}
out=${2:-out/demo}
mkdir -p "$out"
# label | scenario | extra arguments | expected status
runs=(
  "three-arms-a|examples/paper/scara-three-arms-a.yaml||reached"
  "three-arms-b|examples/paper/scara-three-arms-b.yaml||reached"
  "three-arms-c|examples/paper/scara-three-arms-c.yaml||reached"
  "fig11-step-0.08|examples/paper/scara-local-minimum.yaml|--step 0.08|stalled"
  "fig12-step-0.1|examples/paper/scara-local-minimum.yaml|--step 0.1|reached"
  "fig11-scripted|examples/paper/scara-local-minimum-scripted.yaml||reached"
  "fig11-auto|examples/paper/scara-local-minimum.yaml|--planner soo-auto|reached"
  "fig14-default-step|examples/paper/arm3dof-concave.yaml||stalled"
  "fig15-step-0.06|examples/paper/arm3dof-concave.yaml|--step 0.06|reached"
  "fig15-scripted|examples/paper/arm3dof-concave-scripted.yaml||reached"
  "fig14-auto|examples/paper/arm3dof-concave.yaml|--planner soo-auto|reached"
  "three-arms-a-auto|examples/paper/scara-three-arms-a.yaml|--planner soo-auto|reached"
  "fig11-rrtconnect|examples/paper/scara-local-minimum.yaml|--planner rrtconnect|reached"
  "fig14-rrtconnect|examples/paper/arm3dof-concave.yaml|--planner rrtconnect|reached"
  "office-mouse-p5|examples/office/mouse-female-p5.yaml||reached"
  "office-mouse-p95|examples/office/mouse-female-p95.yaml||reached"
  "office-screen-p5-arm|examples/office/screen-female-p5-arm.yaml||stalled"
  "office-screen-p5-torso|examples/office/screen-female-p5-torso.yaml||reached"
  "office-screen-p95-arm|examples/office/screen-female-p95-arm.yaml||reached"
  "office-sequence-p50-sitting|examples/office/sequence-female-p50-sitting.yaml||reached"
  "maintenance-soo|examples/maintenance/housing-male-p50.yaml||stalled"
  "maintenance-guide|examples/maintenance/housing-male-p50-guide.yaml||reached"
  "maintenance-auto|examples/maintenance/housing-male-p50-auto.yaml||reached"
  "maintenance-mocap|examples/maintenance/housing-male-p50-mocap.yaml||reached"
  "maintenance-rrtconnect|examples/maintenance/housing-male-p50.yaml|--planner rrtconnect|reached"
  "cad-housing-step|examples/cad/housing-step.yaml||reached"
  "urdf-panda-into-box|examples/urdf/panda-into-box.yaml||reached"
  "urdf-cobot-bench-p50|examples/urdf/cobot-bench-male-p50.yaml||reached"
)
# The kitchen (docs/kitchen.md) reads real CAD meshes from the shared data folder beside the
# clone (../shared/data/scenes); without it these rows are left out.
if [ -d "$(dirname "$0")/../../shared/data/scenes" ]; then
  runs+=(
    "kitchen-mug-lower-p50|examples/kitchen/mug-lower-shelf-female-p50.yaml||stalled"
    "kitchen-mug-lower-p50-auto|examples/kitchen/mug-lower-shelf-female-p50.yaml|--planner soo-auto|reached"
    "kitchen-mug-high-p95|examples/kitchen/mug-high-shelf-male-p95.yaml||reached"
    "kitchen-mug-high-p5|examples/kitchen/mug-high-shelf-female-p5.yaml||stalled"
  )
fi
rows=""
cards=""
bad=0
for r in "${runs[@]}"; do
  IFS='|' read -r label file args expect <<<"$r"
  # shellcheck disable=SC2086
  line=$("$cli" plan "$file" $args --out "$out/$label" 2>/dev/null)
  code=$?
  echo "$label: $line"
  if [ $code -eq 2 ] || [ $code -eq 1 ]; then bad=1; continue; fi
  status=$(sed -n 's/.*"status": *"\([a-z]*\)".*/\1/p' "$out/$label/result.json" | head -n1)
  verdict=$(sed -n 's/.*"label": *"\([^"]*\)".*/\1/p' "$out/$label/result.json" | head -n1)
  mark="as expected"
  [ "$status" = "$expect" ] || { mark="EXPECTED $expect"; bad=1; }
  rows+="<tr><td><a href=\"#$label\">$label</a></td><td class=\"$status\">$status</td><td>$verdict</td><td>$mark</td><td><code>manikin plan $file $args</code></td></tr>"
  persp=""
  [ -f "$out/$label/perspective.svg" ] && persp="<a href=\"$label/perspective.svg\"><img class=\"thumb\" src=\"$label/perspective.svg\" alt=\"$label in perspective\"></a>"
  cards+="<div class=\"card\" id=\"$label\"><h3>$label <span class=\"$status\">$status</span></h3>"
  cards+="<a href=\"$label/path.svg\"><img class=\"thumb\" src=\"$label/path.svg\" alt=\"$label\"></a>$persp<pre>$line</pre>"
  cards+="<p><a href=\"$label/result.json\">result.json</a> &middot; <a href=\"$label/trajectory.csv\">trajectory.csv</a> &middot; <a href=\"$label/motion.mot\">motion.mot</a> &middot; <a href=\"$label/markers.trc\">markers.trc</a></p></div>"
done
# The ergonomic evaluations (manikin evaluate): the office case's two women, the seated
# sequence, the maintenance housing. Each writes evaluation.json and report.html.
# label | scenario | expected exit status (0: every member reaches every task; 3: someone does not)
evals=(
  "evaluate-office-mouse|examples/office/mouse-female-p5.yaml|0"
  "evaluate-office-sequence|examples/office/sequence-female-p50-sitting.yaml|0"
  "evaluate-maintenance|examples/maintenance/housing-male-p50-guide.yaml|0"
)
erows=""
for r in "${evals[@]}"; do
  IFS='|' read -r label file expect <<<"$r"
  line=$("$cli" evaluate "$file" --out "$out/$label" 2>/dev/null)
  code=$?
  echo "$line"
  [ $code -eq "$expect" ] || bad=1
  erows+="<tr><td><a href=\"$label/report.html\">$label</a></td><td><code>manikin evaluate $file</code></td><td><pre>$line</pre></td></tr>"
done
# A design study (docs/study.md): the office mouse's distance for women and men P5 to P95.
rm -rf "$out/study-office"  # a new study each time (an existing database is only ever resumed)
sline=$("$cli" study examples/studies/office-mouse-distance.yaml --out "$out/study-office" 2>/dev/null)
[ $? -eq 0 ] || bad=1
echo "$sline"
srow="<tr><td><a href=\"study-office/report.html\">study-office</a></td><td><code>manikin study examples/studies/office-mouse-distance.yaml</code></td><td><pre>$sline</pre></td></tr>"
# Motion capture (docs/mocap.md): the maintenance demonstration on the P50 man who made it,
# carried over to a P5 woman.
mline=$("$cli" retarget examples/maintenance/housing-demo.trc --mapping upper_body_13 --member "male P50" --onto "female P5" --out "$out/retarget-demo" 2>&1)
[ $? -eq 0 ] || bad=1
echo "$mline" | tail -n 3
mrow="<tr><td><a href=\"retarget-demo/retarget.svg\">retarget-demo</a></td><td><code>manikin retarget examples/maintenance/housing-demo.trc --mapping upper_body_13 --member \"male P50\" --onto \"female P5\"</code></td><td><pre>$(echo "$mline" | grep -E '^(recording|RMS|time)')</pre></td></tr>"
cat >"$out/index.html.tmp" <<HTML
<!doctype html><html><head><meta charset="utf-8"><title>manikin: the design paper's cases and the office</title>
<style>body{font:14px sans-serif;margin:2em;max-width:1600px}td,th{border-top:1px solid #ccc;padding:4px;vertical-align:top;text-align:left}
.reached{color:#070}.stalled{color:#a00}.limit{color:#a60}pre{margin:0;white-space:pre-wrap;font-size:12px}
nav{background:#f6f6f6;padding:0.5em 1em;display:inline-block}nav a{margin-right:1.5em}
.grid{display:flex;flex-wrap:wrap;gap:12px}.card{border:1px solid #ccc;padding:8px;width:520px}
.card h3{margin:0 0 6px 0;font-size:15px}.thumb{max-width:250px;max-height:190px;margin-right:6px;border:1px solid #eee;vertical-align:top}</style></head>
<body><h1>manikin: the design paper's cases, the office, the maintenance housing</h1>
<nav><a href="#evaluations">Ergonomic evaluations</a><a href="#study">Design study</a><a href="#mocap">Motion capture</a><a href="#runs">Planning runs: table</a><a href="#pictures">Planning runs: pictures</a></nav>
<h2 id="evaluations">Ergonomic evaluations</h2>
<p>Each report says first who fails and why (a verdict per member and task: reached, out of reach, target inside an
obstacle, blocked, start collides, planner gave up), then per member the plan's picture and the end posture in
perspective, the joint torques (MuJoCo inverse dynamics), fatigue, RULA and REBA over time, the visibility of the
looked-at component and accessibility (docs/evaluation.md).</p>
<table><tr><th>report</th><th>command</th><th>summary</th></tr>$erows</table>
<h2 id="study">Design study</h2>
<p>The office mouse from 44 to 84 cm across the desk, for women and men P5 to P95: the study report (the designs ranked,
who fails where and why, the worst cases drawn, the best design against the worst), and a row per member and design point
(verdict, RULA, REBA, F_R) in study-office/study.sqlite, results.csv and results.json; the finding is in docs/study.md.</p>
<table><tr><th>output</th><th>command</th><th>summary</th></tr>$srow</table>
<h2 id="mocap">Motion capture</h2>
<p>The demonstration of the mocap-guided maintenance example (13 markers at 25 Hz, made from a known collision-free
motion: docs/mocap.md) retargeted onto the P50 man who made it and carried over to a P5 woman (retarget-demo/onto/): joint angles (CSV, OpenSim .mot), residuals and the pictures.</p>
<table><tr><th>output</th><th>command</th><th>summary</th></tr>$mrow</table>
<h2 id="runs">Planning runs</h2>
<p>Each row is one <code>manikin plan</code> run (its result.json, trajectory.csv, path.svg and, for a spatial robot,
perspective.svg are in the folder named by its label); "stalled" rows are the paper's local minima, expected.
See docs/paper-cases.md for how the scenes were designed and what the office runs show.</p>
<table><tr><th>run</th><th>status</th><th>verdict</th><th>check</th><th>command</th></tr>$rows</table>
<h2 id="pictures">Pictures</h2>
<div class="grid">$cards</div></body></html>
HTML
mv "$out/index.html.tmp" "$out/index.html"
echo
echo "Open $out/index.html for the table, the pictures and the evaluation reports."
exit $bad
