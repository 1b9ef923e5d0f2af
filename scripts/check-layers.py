#!/usr/bin/env python3
"""Fails when a source includes a header of a layer above its own (docs/ARCHITECTURE.md).

Layers, lowest first; a file may include headers of its own layer and of the layers below.
physics, ergo and render are side by side: none of them includes another. Every header in
include/manikin/ must be listed, so that a new header gets a layer when it is added.

    python3 scripts/check-layers.py [REPO]      exit 0: clean, 1: violations (listed)
"""
import pathlib
import re
import sys

# layer -> (rank, headers in include/manikin/, source folder under src/)
LAYERS = {
    "core": (0, ["core.hpp", "text.hpp", "stop.hpp", "input_file.hpp"], None),
    "kinematics": (1, ["kinematics.hpp", "comfort.hpp"], "kinematics"),
    "body": (2, ["robot.hpp", "anthropometry.hpp", "manikin.hpp"], "body"),
    "scene": (2, ["scene.hpp", "mesh_file.hpp", "cad_file.hpp", "helper_file.hpp"], "scene"),
    "collision": (3, ["collision.hpp"], "collision"),
    "mocap": (3, ["mocap.hpp", "retarget.hpp", "mocap_stream.hpp"], "mocap"),
    "plan": (4, ["goal.hpp", "plan.hpp", "path.hpp", "advisor.hpp", "verdict.hpp"], "plan"),
    "physics": (5, ["physics.hpp"], "physics"),
    "ergo": (5, ["fatigue.hpp", "strength.hpp", "rula.hpp", "reba.hpp", "posture_angles.hpp", "visibility.hpp"], "ergo"),
    "render": (5, ["render.hpp"], "render"),
    "study": (6, ["scenario.hpp", "study.hpp"], "study"),
    "evaluate": (7, ["accessibility.hpp", "evaluate.hpp"], "evaluate"),
    "io": (8, ["scenario_file.hpp", "result.hpp", "mjcf_export.hpp", "scenario_edit.hpp", "mocap_mapping.hpp", "mocap_output.hpp", "study_file.hpp", "output_folder.hpp", "urdf.hpp", "opensim.hpp"], "io"),
    "studio": (9, ["studio.hpp"], "studio"),
    "studies": (9, ["study_run.hpp", "study_report.hpp", "study_optimise.hpp"], "studies"),
}
APPS_RANK = 10


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    header_layer = {}
    for layer, (_, headers, _) in LAYERS.items():
        for h in headers:
            header_layer[h] = layer
    problems = []
    present = {p.name for p in (root / "include" / "manikin").glob("*.hpp")}
    for h in sorted(present - set(header_layer)):
        problems.append(f"include/manikin/{h}: not assigned to a layer in scripts/check-layers.py")

    def check(path: pathlib.Path, layer: str, rank: int) -> None:
        text = path.read_text(encoding="utf-8", errors="replace")
        for no, line in enumerate(text.splitlines(), 1):
            m = re.match(r'\s*#\s*include\s*"manikin/([A-Za-z0-9_]+\.hpp)"', line)
            if not m:
                continue
            h = m.group(1)
            other = header_layer.get(h)
            if other is None:
                continue  # reported above if it exists
            other_rank = LAYERS[other][0]
            same_level_peer = other_rank == rank and other != layer
            if other_rank > rank or same_level_peer:
                problems.append(f"{path.relative_to(root)}:{no}: the {layer} layer includes manikin/{h} "
                                f"of the {other} layer, which is {'beside' if same_level_peer else 'above'} it")

    for layer, (rank, headers, folder) in LAYERS.items():
        for h in headers:
            p = root / "include" / "manikin" / h
            if p.exists():
                check(p, layer, rank)
        if folder:
            for p in sorted((root / "src" / folder).rglob("*.[ch]pp")):
                check(p, layer, rank)
    for d in sorted((root / "src").iterdir()):
        if d.is_dir() and d.name not in {f for (_, _, f) in LAYERS.values() if f}:
            problems.append(f"src/{d.name}/: a source folder with no layer in scripts/check-layers.py")
    for p in sorted((root / "apps").rglob("*.cpp")):
        check(p, "apps", APPS_RANK)
    for p in problems:
        print(p)
    if problems:
        print(f"check-layers: {len(problems)} problem(s)")
        return 1
    print("check-layers: every include goes down the layers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
