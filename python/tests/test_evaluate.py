"""evaluate() on the office example returns the numbers the CLI writes to evaluation.json."""

import json
import math
import os
import subprocess

import pytest

import manikin

# Wall-clock measurements differ between two runs; everything else must be equal.
TIMES = {"elapsed_ms", "verify_ms", "stage_ms", "elapsed_s"}


def same(a, b, where="$"):
    if isinstance(a, dict):
        assert isinstance(b, dict), where
        ka = {k for k in a if k not in TIMES}
        kb = {k for k in b if k not in TIMES}
        assert ka == kb, (where, ka ^ kb)
        for k in ka:
            same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert isinstance(b, (int, float)), where
        if math.isnan(a):
            assert math.isnan(b), where
        else:
            assert a == pytest.approx(b, rel=1e-9, abs=1e-12), where
    else:
        assert a == b, where


def test_evaluate_equals_the_clis_evaluation_json(example, cli, tmp_path):
    path = example("office/mouse-female-p5.yaml")
    out = tmp_path / "cli"
    run = subprocess.run([cli, "evaluate", path, "--members", "female P5", "--threads", "1", "--out", str(out)],
                         capture_output=True, text=True)
    assert run.returncode in (0, 3), run.stderr
    cli_json = json.loads((out / "evaluation.json").read_text())

    s = manikin.load_scenario(path)
    e = manikin.evaluate(s, members=["female P5"], threads=1)
    d = e.to_dict()
    same(d, cli_json)
    # The typed accessors say what the dict says.
    assert len(e.members) == 1
    m = e.members[0]
    dm = d["members"][0]
    assert m.member == "female P5"
    assert m.stature == pytest.approx(manikin.member_from_description("female P5").stature)
    assert m.plan.reached == m.reached_all == e.all_reached
    assert m.torque.shape == (len(m.time), 28)
    assert m.rula_max >= 1 and m.tasks[0].rula_max >= 1
    assert m.plan.final_distance <= s.tolerance
    assert json.dumps(dm).count("rula") > 0
    assert json.loads(e.to_json()) == json.loads(json.dumps(d))


def test_rula_of_a_posture(example):
    s = manikin.load_scenario(example("office/mouse-female-p5.yaml"))
    r = manikin.rula_from_posture(s, s.start)
    assert 1 <= r["grand"] <= 7 and r["worse_side"] in ("right", "left")
    assert set(r["right"]) >= {"upper_arm", "lower_arm", "wrist", "neck", "trunk", "grand"}
    arm = manikin.load_scenario(example("paper/arm3dof-concave.yaml"))
    with pytest.raises(ValueError, match="manikin"):
        manikin.rula_from_posture(arm, arm.start)
    with pytest.raises(manikin.InputError):
        manikin.evaluate(s, members=["female P500"])
