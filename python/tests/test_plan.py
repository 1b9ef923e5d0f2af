"""Planning with an advisor written in Python: the maintenance example stalls alone and
reaches when a Python object answers its stall with the operator's guide points; exceptions
from the advisor come back as Python exceptions; the GIL is released while planning."""

import os
import pathlib
import threading
import time

import numpy as np
import pytest

import manikin

# examples/maintenance/housing-male-p50-guide.yaml's guide: in front of the opening, then into
# it (cm there, m here).
GUIDE = [[0.14, -0.20, 1.00], [0.18, -0.20, 1.10]]


REPO = pathlib.Path(os.environ.get("MANIKIN_REPO", pathlib.Path(__file__).resolve().parents[2]))
HOUSING = str(REPO / "examples/maintenance/housing-male-p50.yaml")


@pytest.fixture(scope="module")
def housing():
    return manikin.load_scenario(HOUSING)


def test_the_scenario_is_read(housing):
    assert housing.name == "housing-male-p50"
    assert housing.member == "male P50" and housing.robot.model.num_dof == 28
    assert housing.planner == "soo" and housing.step == pytest.approx(np3(3))
    assert len(housing.tasks) == 1 and housing.tasks[0].kind == "reach"
    np.testing.assert_allclose(housing.tasks[0].target, [0.46, -0.20, 1.09])
    assert housing.tasks[0].active_dofs == list(range(6, 13))
    assert housing.num_interventions == 0


def np3(deg):
    return np.deg2rad(deg)


def test_without_an_advisor_it_stalls(housing):
    r = manikin.plan_scenario(housing)
    assert r.status == "stalled" and not r.reached
    assert r.final_distance > 0.2
    assert r.stall_count == 1 and r.stalls[0].intervention == "none"
    assert r.verdict.kind != "reached"


def test_a_python_advisor_with_guide_points_reaches(housing):
    advisor = manikin.GuideAdvisor({1: GUIDE})
    r = manikin.plan_scenario(housing, advisor=advisor)
    assert r.status == "reached" and r.reached and r.collision_free
    assert r.final_distance <= housing.tolerance
    assert len(advisor.calls) == 1
    stall = advisor.calls[0]
    assert stall.stall_index == 1 and stall.kind in ("repeated_posture", "no_valid_candidate")
    assert stall.distance > 0.2 and stall.path.shape[1] == 28 and stall.posture.shape == (28,)
    np.testing.assert_allclose(stall.target, [0.46, -0.20, 1.09])
    rec = r.stalls[0]
    assert rec.intervention == "follow_points" and rec.source == "python-guide" and rec.applied
    # The path: the start first, every posture free, the hand's trace ending at the part.
    path = r.path
    assert path.shape == (len(r.end_effector), 28) or path.shape[1] == 28
    np.testing.assert_allclose(path[0], housing.start)
    assert manikin.make_world(housing).path_is_free(path)
    assert np.linalg.norm(r.end_effector[-1] - housing.tasks[0].target) <= housing.tolerance
    assert r.path_length > 0.3
    j = manikin.result_to_json(housing, r)
    assert j["status"] == "reached" and j["stalls"][0]["source"] == "python-guide"


def test_a_plain_class_with_several_interventions(housing):
    class StepAndGuide:
        def __init__(self):
            self.seen = []

        def advise(self, stall):
            self.seen.append(stall.stall_index)
            if stall.stall_index == 1:
                return [manikin.Intervention.set_step(np3(2.5)), manikin.Intervention.follow_points(GUIDE)]
            return manikin.Intervention.decline()

    a = StepAndGuide()
    r = manikin.plan_scenario(housing, advisor=a)
    assert a.seen[0] == 1
    kinds = [s.intervention for s in r.stalls if s.stall == 1]
    assert kinds == ["set_step", "follow_points"]
    assert all(s.source == "python" for s in r.stalls if s.stall == 1)
    assert r.reached


class Boom(Exception):
    pass


def test_an_advisor_exception_propagates(housing):
    class Raises:
        def advise(self, stall):
            raise Boom(f"no idea at stall {stall.stall_index}")

    with pytest.raises(Boom, match="no idea at stall 1"):
        manikin.plan_scenario(housing, advisor=Raises())
    # The library is still usable afterwards (no deadlock, the GIL is back).
    assert manikin.plan_scenario(housing, advisor=manikin.GuideAdvisor({1: GUIDE})).reached


def test_a_wrong_answer_is_a_type_error(housing):
    class Wrong:
        def advise(self, stall):
            return 42

    with pytest.raises(TypeError, match="must return an Intervention"):
        manikin.plan_scenario(housing, advisor=Wrong())
    with pytest.raises(TypeError, match="advise"):
        manikin.plan_scenario(housing, advisor=object())


# A SCARA whose first link is caught between two posts: the target behind it has free goal
# postures, but none is connected to the start, so RRT-Connect searches its whole time limit.
TRAPPED = """
name: trapped
units: {length: cm, angle: deg}
robot: {preset: scara3r, links: [30, 30, 30], width: 2, thickness: 2}
start: [0, 0, 0]
target: [-50, 0, 0]
tolerance: 1
obstacles:
  - {type: box, name: post_left, center: [0, 15, 0], size: [4, 4, 10]}
  - {type: box, name: post_right, center: [0, -15, 0], size: [4, 4, 10]}
planner: {algorithm: rrtconnect, rrt: {time_limit: 0.5}}
"""


def spin_while(call):
    """Runs call() while another Python thread counts; returns (result, counts per second
    during the call, counts per second of the thread alone)."""
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        c0, t0 = count[0], time.perf_counter()
        time.sleep(0.2)  # the thread alone (sleep releases the GIL)
        alone = (count[0] - c0) / (time.perf_counter() - t0)
        c0, t0 = count[0], time.perf_counter()
        result = call()
        elapsed = time.perf_counter() - t0
        during = (count[0] - c0) / elapsed
    finally:
        stop.set()
        t.join()
    return result, during, alone, elapsed


def test_the_gil_is_released_while_planning():
    s = manikin.parse_scenario(TRAPPED, "trapped.yaml")
    r, during, alone, elapsed = spin_while(lambda: manikin.plan_scenario(s))
    assert r.status == "limit" and r.verdict.kind == "planner_gave_up"
    assert elapsed > 0.4
    # Holding the GIL for the whole plan, the thread would not count at all while it runs.
    assert during > 0.25 * alone, (during, alone)
    rows, during, alone, elapsed = spin_while(
        lambda: manikin.plan_population(manikin.load_scenario(HOUSING), ["female P5", "male P95"] * 3, threads=1))
    assert all(p.reached for p in rows) and during > 0.25 * alone, (during, alone)


def test_cancel_and_timeout(housing):
    flag = manikin.CancelFlag()
    flag.set()
    r = manikin.plan_scenario(housing, cancel=flag)
    assert r.status == "cancelled" and r.iterations <= 1
    s = manikin.parse_scenario(TRAPPED, "trapped.yaml")
    t0 = time.perf_counter()
    r = manikin.plan_scenario(s, timeout=0.05)
    assert time.perf_counter() - t0 < 0.4 and not r.reached
    # A flag set from another thread while the planner runs.
    flag = manikin.CancelFlag()
    threading.Timer(0.05, flag.set).start()
    t0 = time.perf_counter()
    r = manikin.plan_scenario(s, cancel=flag)
    assert time.perf_counter() - t0 < 0.4 and not r.reached
    with pytest.raises(ValueError, match="timeout"):
        manikin.plan_scenario(s, timeout=-1)


def test_members_and_the_population(housing):
    women = manikin.scenario_for_member(housing, "female P5")
    assert women.member == "female P5"
    assert women.robot.model.num_dof == 28
    rows = manikin.plan_population(housing, ["male P50", "female P5"], threads=2)
    assert [r.member for r in rows] == ["male P50", "female P5"]
    one = manikin.plan_member(housing, "male P50")
    assert one.reached == rows[0].reached and one.plan.final_distance == pytest.approx(rows[0].plan.final_distance)
    with pytest.raises(manikin.InputError):
        manikin.scenario_for_member(housing, "robot P50")


def test_scenario_settings(housing):
    s = housing.copy()
    s.step = np3(1.0)
    assert housing.step == pytest.approx(np3(3))
    with pytest.raises(ValueError):
        s.planner = "astar"
    with pytest.raises(ValueError):
        s.start = np.zeros(5)
    s.add_intervention("{on_stall: 1, follow_guide: {points: [[14, -20, 100], [18, -20, 110]]}}")
    assert s.num_interventions == 1
    s.step = np3(3)
    assert manikin.plan_scenario(s).reached  # the script alone, as housing-male-p50-guide.yaml
    with pytest.raises(manikin.InputError):
        s.add_intervention("{on_stall: 1, set_stepp: 2}")
