"""Forward kinematics against a hand computation, Jacobians against finite differences, the
body's presets and members, and the errors bad input raises."""

import math

import numpy as np
import pytest

import manikin


def mdh(alpha, d, theta, r):
    """Rot(x, alpha) Trans(x, d) Rot(z, theta) Trans(z, r), by hand."""
    ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
    rx = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1.0]])
    tx = np.eye(4)
    tx[0, 3] = d
    rz = np.array([[ct, -st, 0, 0], [st, ct, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    tz = np.eye(4)
    tz[2, 3] = r
    return rx @ tx @ rz @ tz


def hand_fk(model, q):
    frames = []
    for j in model.joints:
        theta, r = j.theta, j.r
        if j.type != "fixed":
            k = model.dof_index(j.name)
            if j.type == "revolute":
                theta += q[k]
            else:
                r += q[k]
        parent = model.base if j.antecedent < 0 else frames[j.antecedent]
        frames.append(parent @ mdh(j.alpha, j.d, theta, r))
    return np.array(frames)


def test_arm3dof_matches_the_cpp_test_numbers():
    d3, d4 = 0.40, 0.30
    arm = manikin.make_arm3dof(d3, d4, 0.03)
    model = arm.model
    assert model.num_dof == 3 and model.num_frames == 4
    assert model.dof_names() == ["shoulder_yaw", "shoulder_pitch", "elbow"]
    hand = model.end_effector
    T = manikin.forward_kinematics(model, np.zeros(3))
    assert T.shape == (4, 4, 4)
    np.testing.assert_allclose(T[2, :3, 3], [d3, 0, 0], atol=1e-14)
    np.testing.assert_allclose(T[hand, :3, 3], [d3 + d4, 0, 0], atol=1e-14)
    np.testing.assert_allclose(T[1, :3, 2], [0, -1, 0], atol=1e-14)  # frame 1's z axis is -y0
    T = manikin.forward_kinematics(model, [0, math.pi / 2, 0])
    np.testing.assert_allclose(T[hand, :3, 3], [0, 0, d3 + d4], atol=1e-14)
    T = manikin.forward_kinematics(model, [math.pi / 2, 0, math.pi / 2])
    np.testing.assert_allclose(T[2, :3, 3], [0, d3, 0], atol=1e-14)


def test_fk_equals_a_hand_computation_of_the_mdh_chain():
    arm = manikin.make_arm3dof(0.4, 0.3, 0.03)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(arm.model.lower_limits, arm.model.upper_limits)
        np.testing.assert_allclose(manikin.forward_kinematics(arm.model, q), hand_fk(arm.model, q), atol=1e-12)


def test_fk_of_a_user_table_with_a_base_and_a_prismatic_joint():
    base = np.eye(4)
    base[:3, 3] = [0.1, -0.2, 0.3]
    c, s = math.cos(0.4), math.sin(0.4)
    base[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    joints = [
        manikin.MdhJoint("a", -1, "revolute", alpha=0.0, d=0.0),
        manikin.MdhJoint("b", 0, "prismatic", alpha=math.pi / 2, d=0.2, lower=0.0, upper=0.5),
        manikin.MdhJoint("c", 1, "revolute", alpha=-math.pi / 2, d=0.1, theta=0.3),
        manikin.MdhJoint("tool", 2, "fixed", d=0.15),
    ]
    model = manikin.KinematicModel(joints, base=base)
    q = np.array([0.7, 0.25, -1.1])
    np.testing.assert_allclose(manikin.forward_kinematics(model, q), hand_fk(model, q), atol=1e-12)
    assert model.frame_names() == ["a", "b", "c", "tool"]
    assert model.dof_index("tool") == -1 and model.dof_index("b") == 1


def rotation_log(R):
    angle = math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2)))
    if angle < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w * angle / (2 * math.sin(angle))


def check_jacobian(model, q, frame, point=None, h=1e-6):
    frame_index = frame if isinstance(frame, int) else model.frame_index(frame)
    J = manikin.frame_jacobian(model, q, frame, point)
    assert J.shape == (6, model.num_dof)
    p = np.zeros(3) if point is None else np.asarray(point, float)
    fd = np.zeros_like(J)
    for k in range(model.num_dof):
        dq = np.zeros(model.num_dof)
        dq[k] = h
        Tp = manikin.forward_kinematics(model, q + dq)[frame_index]
        Tm = manikin.forward_kinematics(model, q - dq)[frame_index]
        fd[:3, k] = ((Tp[:3, :3] @ p + Tp[:3, 3]) - (Tm[:3, :3] @ p + Tm[:3, 3])) / (2 * h)
        fd[3:, k] = rotation_log(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
    np.testing.assert_allclose(J, fd, atol=1e-7)


def test_jacobian_equals_finite_differences_of_fk():
    arm = manikin.make_arm3dof(0.4, 0.3, 0.03)
    check_jacobian(arm.model, np.array([0.3, -0.4, 1.2]), -1)
    check_jacobian(arm.model, np.array([-1.0, 0.2, 0.5]), 2, point=[0.1, 0.02, -0.03])
    man = manikin.make_manikin(manikin.member_from_description("female P5"))
    q = manikin.manikin_posture(man.model, "standing") + np.random.default_rng(5).uniform(-0.3, 0.3, 28)
    check_jacobian(man.model, q, "r_hand")
    check_jacobian(man.model, q, "eyes")


def test_the_manikin_of_a_member():
    member = manikin.member_from_description("female P5")
    assert member.sex == "female"
    assert 1.45 < member.stature < 1.60
    tall = manikin.member_from_description("male P95")
    assert tall.stature > member.stature
    assert manikin.stature_at_percentile("male", 95) == pytest.approx(tall.stature)
    robot = manikin.make_manikin(member)
    model = robot.model
    assert robot.name == "manikin" and model.num_dof == 28
    assert model.dof_names()[9] == "r_elbow_flexion" and model.dof_index("r_elbow_flexion") == 9
    assert model.lower_limits.shape == (28,) and np.all(model.lower_limits < model.upper_limits)
    assert manikin.manikin_joint_group(model, "right_arm") == list(range(6, 13))
    assert robot.mass == pytest.approx(member.weight, rel=1e-9)
    # The hand hangs below the shoulder standing; the head is near the top of the stature.
    P = manikin.frame_positions(model, manikin.manikin_posture(model, "standing"))
    assert P[model.frame_index("r_hand"), 2] < P[model.frame_index("r_shoulder"), 2]
    legs = manikin.segment_lengths(member)
    # Made standing on the floor at the origin: the pelvis at hip height; placed elsewhere, turned.
    np.testing.assert_allclose(P[model.frame_index("pelvis")], [0, 0, legs.hip_height], atol=1e-12)
    manikin.place_manikin(robot, [0.5, 0.2, 0.1], facing=math.pi / 2)
    P = manikin.frame_positions(robot.model, np.zeros(28))
    np.testing.assert_allclose(P[robot.model.frame_index("pelvis")], [0.5, 0.2, 0.1 + legs.hip_height], atol=1e-12)
    gaze = manikin.forward_kinematics(robot.model, np.zeros(28))[robot.model.frame_index("eyes"), :3, 0]
    np.testing.assert_allclose(gaze, [0, 1, 0], atol=1e-12)  # facing +y


def test_ik_reaches_a_point():
    arm = manikin.make_arm3dof(0.4, 0.3, 0.03)
    target = manikin.frame_positions(arm.model, [0.4, 0.3, 0.9])[-1]
    r = manikin.solve_ik(arm.model, target, np.array([0.0, 0.1, 0.5]))
    assert r.converged
    np.testing.assert_allclose(manikin.frame_positions(arm.model, r.q)[-1], target, atol=2e-4)


def test_bad_input_raises_python_exceptions(tmp_path):
    arm = manikin.make_arm3dof(0.4, 0.3, 0.03)
    with pytest.raises(ValueError, match="has 2 values"):
        manikin.forward_kinematics(arm.model, [0.0, 0.0])
    with pytest.raises(ValueError, match="no frame named"):
        manikin.frame_jacobian(arm.model, np.zeros(3), "nose")
    with pytest.raises(TypeError):
        manikin.forward_kinematics(arm.model, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="antecedent|precede|row"):
        manikin.KinematicModel([manikin.MdhJoint("a", 3)])
    with pytest.raises(manikin.InputError) as e:
        manikin.member_from_description("female P150")
    assert isinstance(e.value, ValueError) and ("P150" in str(e.value) or "99" in str(e.value))
    with pytest.raises(manikin.InputError) as e:
        manikin.load_scenario(tmp_path / "missing.yaml")
    assert e.value.file.endswith("missing.yaml") and e.value.line == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nrobot: {preset: arm3dof, links: [40, 30], radius: 2}\nunits: {length: cm}\ntarget: [1, 2]\n")
    with pytest.raises(manikin.InputError) as e:
        manikin.load_scenario(str(bad))
    assert e.value.file == str(bad) and e.value.line == 4 and e.value.column > 0
    assert str(e.value).startswith(f"{bad}:4:")
