"""Third-party arms from their unmodified URDFs (pip example-robot-data) against Pinocchio (pip
pin): forward kinematics, the Jacobian (LOCAL_WORLD_ALIGNED, in the base frame) and the mass
matrix of the whole tree (fingers, hand, flanges included) with every non-chain joint locked."""
import numpy as np
import pinocchio as pin
import pytest

import freeswing as fs

from third_party_arms import erd_path, erd_robots

# (file, base_link, tip_link, joints): None = the loader's default.
ARMS = [
    ("panda_description/urdf/panda.urdf", None, None, 7),            # fingers: prismatic side branch
    ("panda_description/urdf/panda.urdf", None, "panda_link8", 7),   # hand + fingers past the tip
    ("panda_description/urdf/panda.urdf", "panda_link2", "panda_hand", 5),  # base inside the tree
    ("xarm_description/urdf/xarm7.urdf", None, None, 7),             # ±360° joints
    ("xarm_description/urdf/xarm7.urdf", "link_base", "link7", 7),
    ("ur_description/urdf/ur5_robot.urdf", None, "tool0", 6),
    ("ur_description/urdf/ur5_gripper.urdf", None, "tool0", 6),
    ("kinova_description/robots/kinova.urdf", None, "j2s6s200_end_effector", 6),  # continuous
]


def _pin_q(model, robot, q):
    """Pinocchio configuration: the chain joints at q, every other joint at zero."""
    qp = pin.neutral(model)
    for label, x in zip(robot.joint_labels, q):
        j = model.joints[model.getJointId(label)]
        if j.nq == 2:  # continuous (unbounded revolute): cos, sin
            qp[j.idx_q:j.idx_q + 2] = np.cos(x), np.sin(x)
        else:
            qp[j.idx_q] = x
    return qp


@pytest.mark.parametrize("rel, base, tip, n", ARMS, ids=[f"{a[0].split('/')[-1]}:{a[1]}:{a[2]}" for a in ARMS])
def test_fk_jacobian_mass_matrix_match_pinocchio(rel, base, tip, n):
    path = str(erd_path(rel))
    robot = fs.Robot.from_file(path, base_link=base, tip_link=tip)
    assert robot.n == n
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    tip_name = tip or robot_tip(robot, model)
    fid = model.getFrameId(tip_name)
    bid = model.getFrameId(robot.link_labels[0])
    vidx = [model.joints[model.getJointId(lb)].idx_v for lb in robot.joint_labels]
    rng = np.random.default_rng(3)
    for q in rng.uniform(robot.lower, robot.upper, size=(6, robot.n)):
        qp = _pin_q(model, robot, q)
        pin.forwardKinematics(model, data, qp)
        pin.updateFramePlacements(model, data)
        B = data.oMf[bid].homogeneous
        T = np.linalg.inv(B) @ data.oMf[fid].homogeneous
        np.testing.assert_allclose(robot.fk(q), T, atol=1e-12)
        J = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)[:, vidx]
        Rb = B[:3, :3].T
        J = np.vstack([Rb @ J[:3], Rb @ J[3:]])
        np.testing.assert_allclose(robot.jacobian(q), J, atol=1e-12)
        M = pin.crba(model, data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        Msub = M[np.ix_(vidx, vidx)]
        np.testing.assert_allclose(robot.mass_matrix(q), Msub, atol=1e-10 * np.abs(Msub).max())


def robot_tip(robot, model):
    """The tip the loader chose by default: the frame whose placement is the end-effector."""
    tips = {"panda": "panda_hand_tcp", "UF_ROBOT": "link_eef"}
    return tips[robot.name]


def test_default_tip_is_the_only_revolute_leaf():
    # Panda: the fingers are prismatic, so the hand's TCP is the only leaf a revolute chain ends at.
    panda = erd_robots()["panda"]
    assert panda.link_labels[0] == "panda_link0" and panda.n == 7
    model = pin.buildModelFromUrdf(str(erd_path("panda_description/urdf/panda.urdf")))
    data = model.createData()
    q = np.zeros(7)
    pin.framesForwardKinematics(model, data, _pin_q(model, panda, q))
    np.testing.assert_allclose(panda.fk(q), data.oMf[model.getFrameId("panda_hand_tcp")].homogeneous, atol=1e-12)


def test_side_branches_carry_mass():
    """The hand and the fingers (a prismatic side branch) ride on link 7: its mass is theirs
    plus its own, as the URDF lists them, and Pinocchio's joint 7 subtree agrees."""
    import xml.etree.ElementTree as ET

    path = erd_path("panda_description/urdf/panda.urdf")
    mass = {l.get("name"): float(l.find("inertial/mass").get("value"))
            for l in ET.parse(path).getroot().findall("link") if l.find("inertial") is not None}
    carried = ["panda_link7", "panda_link8", "panda_hand", "panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"]
    panda = erd_robots()["panda"]
    assert panda.link_masses[6] == pytest.approx(sum(mass.get(l, 0.0) for l in carried), rel=1e-12)
    assert panda.link_masses[6] > mass["panda_link7"] + 2 * mass["panda_leftfinger"] - 1e-12
    model = pin.buildModelFromUrdf(str(path))
    j7 = model.getJointId("panda_joint7")
    subtree = sum(model.inertias[j].mass for j in range(1, model.njoints) if j == j7 or model.parents[j] == j7)
    assert panda.link_masses[6] == pytest.approx(subtree, rel=1e-12)


@pytest.mark.parametrize("rel, tip", [("ur_description/urdf/ur5_robot.urdf", None),
                                      ("kinova_description/robots/kinova.urdf", None)])
def test_several_tips_listed(rel, tip):
    path = str(erd_path(rel))
    with pytest.raises(fs.InputError, match="several tips") as e:
        fs.Robot.from_file(path)
    assert path in str(e.value)
    if "ur5" in rel:
        assert "'ee_link'" in str(e.value) and "'tool0'" in str(e.value)


def test_prismatic_and_bad_links_refused_by_name():
    path = str(erd_path("panda_description/urdf/panda.urdf"))
    with pytest.raises(fs.InputError, match="panda_finger_joint1.*prismatic") as e:
        fs.Robot.from_file(path, tip_link="panda_leftfinger")
    assert path in str(e.value)
    with pytest.raises(fs.InputError, match="tip_link 'nope': no such link .*panda_link7"):
        fs.Robot.from_file(path, tip_link="nope")
    with pytest.raises(fs.InputError, match="base_link 'nope'"):
        fs.Robot.from_file(path, base_link="nope")
    with pytest.raises(fs.InputError, match="'panda_link3' is not below base_link 'panda_link5'"):
        fs.Robot.from_file(path, base_link="panda_link5", tip_link="panda_link3")


def _urdf(joints, extra=""):
    links = sorted({x for j in joints for x in (j[2], j[3])})
    xml = "<robot name='t'>" + "".join(
        f"<link name='{l}'><inertial><mass value='1'/><inertia ixx='1' iyy='1' izz='1' ixy='0' ixz='0' iyz='0'/>"
        "</inertial></link>" for l in links)
    for name, typ, parent, child, more in joints:
        xml += (f"<joint name='{name}' type='{typ}'><parent link='{parent}'/><child link='{child}'/>"
                f"<origin xyz='0 0 0.5'/><axis xyz='0 1 0'/>{more}</joint>")
    return xml + extra + "</robot>"


LIM = "<limit lower='-1' upper='1' effort='1' velocity='1'/>"


def test_mimic_joint_in_chain_refused(tmp_path):
    u = tmp_path / "mimic.urdf"
    u.write_text(_urdf([("a", "revolute", "l0", "l1", LIM), ("b", "revolute", "l1", "l2", LIM + "<mimic joint='a'/>")]))
    with pytest.raises(fs.InputError, match=r"URDF joint 'b' is a mimic joint \(it follows 'a'\)") as e:
        fs.Robot.from_file(str(u))
    assert str(u) in str(e.value)
    with pytest.raises(fs.InputError, match=r"mimic.urdf: URDF joint 'b' is a mimic joint"):
        fs.Robot.from_file(str(u), tip_link="l2")


def test_ranges_over_two_turns_named(tmp_path):
    u = tmp_path / "wide.urdf"
    u.write_text(_urdf([("shoulder", "revolute", "l0", "l1", "<limit lower='-7' upper='7' effort='1' velocity='1'/>")]))
    with pytest.raises(fs.InputError, match=r"wide.urdf: robot 't', joint J1 \('shoulder'\): limit range exceeds 720 deg"):
        fs.Robot.from_file(str(u))


def test_continuous_joint_two_turns_and_sweep_covers_one(tmp_path):
    kinova = fs.Robot.from_file(str(erd_path("kinova_description/robots/kinova.urdf")),
                                tip_link="j2s6s200_end_effector")
    assert kinova.joint_continuous == [True, False, False, True, False, True]
    np.testing.assert_allclose(kinova.lower[[0, 3, 5]], -2 * np.pi)
    np.testing.assert_allclose(kinova.upper[[0, 3, 5]], 2 * np.pi)


def test_collision_shapes_follow_their_links():
    """Every URDF <collision> of the chain's links and of the side links lumped into them, at the
    world pose Pinocchio's collision model gives it."""
    path = erd_path("panda_description/urdf/panda.urdf")
    panda = fs.Robot.from_file(str(path))
    model = pin.buildModelFromUrdf(str(path))
    share = path.parents[3]  # …/share, so package://example-robot-data/… resolves
    geom = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.COLLISION, package_dirs=[str(share.parent)])
    data, gdata = model.createData(), geom.createData()
    q = np.radians([10, -20, 30, -90, 40, 100, -50])
    pin.updateGeometryPlacements(model, data, geom, gdata, _pin_q(model, panda, q))
    theirs = {g.name: gdata.oMg[i].homogeneous for i, g in enumerate(geom.geometryObjects)}
    frames = [np.eye(4)] + list(panda.body_frames(q))
    ours = {}
    for i, shapes in enumerate(panda.collision):
        for s in shapes:
            k = sum(1 for name in ours if name.rsplit("_", 1)[0] == s["link"])
            ours[f"{s['link']}_{k}"] = frames[i] @ s["pose"]
    assert sorted(ours) == sorted(theirs)
    for name, T in ours.items():
        np.testing.assert_allclose(T, theirs[name], atol=1e-12, err_msg=name)
    # The fingers' and hand's shapes travel with link 7.
    assert {s["link"] for s in panda.collision[7]} == {"panda_link7", "panda_hand", "panda_leftfinger", "panda_rightfinger"}
