"""The firmware's closed-form leg kinematics against an independent chain built
straight from the URDF.

Nothing here comes from the C code or the generated header: each leg's chain
(trunk -> HAA -> HFE -> KFE -> foot, plus the foot's collision-sphere origin) is
assembled from the URDF joint origins (xyz, rpy) and axes with numpy
homogeneous transforms; the Jacobian is the geometric one, axis x (p - joint).
The firmware side is reached through build/test/kin_dump (built by
`make build/test/kin_dump`: KIN_DUMP of test/kin/kin.mk, built by make test-c and make test-py).
"""
import pathlib
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
URDF = ROOT / "sim_bridge" / "model" / "hyq.urdf"
KIN_DUMP = ROOT / "build" / "test" / "kin_dump"
LEGS = ("lf", "rf", "lh", "rh")          # firmware leg order 0..3
N_CONFIGS = 400
TOL_POS = 1e-5                           # m, float32 firmware vs float64 chain
TOL_JAC = 1e-5                           # m/rad


def _vec(text, default="0 0 0"):
    return np.array([float(v) for v in (text if text is not None else default).split()])


def _rpy_matrix(rpy):
    """URDF rpy: fixed-axis roll about x, then pitch about y, then yaw about z."""
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _transform(xyz, rpy):
    t = np.eye(4)
    t[:3, :3] = _rpy_matrix(rpy)
    t[:3, 3] = xyz
    return t


def _axis_rotation(axis, angle):
    """Rodrigues rotation about a unit axis, as a 4x4 transform."""
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = np.eye(4)
    t[:3, :3] = np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx
    return t


class UrdfLeg:
    """The kinematic chain trunk -> foot-sphere centre of one leg."""

    def __init__(self, root, leg):
        joints = {j.get("name"): j for j in root.findall("joint")}
        links = {l.get("name"): l for l in root.findall("link")}
        self.revolute = []
        for jn in ("haa", "hfe", "kfe"):
            j = joints["%s_%s_joint" % (leg, jn)]
            assert j.get("type") == "revolute"
            o = j.find("origin")
            self.revolute.append((_transform(_vec(o.get("xyz")), _vec(o.get("rpy"))),
                                  _vec(j.find("axis").get("xyz"))))
            lim = j.find("limit")
            self.revolute[-1] += ((float(lim.get("lower")), float(lim.get("upper"))),)
        assert joints["%s_haa_joint" % leg].find("parent").get("link") == "trunk"
        foot = joints["%s_foot_joint" % leg]
        assert foot.get("type") == "fixed"
        assert foot.find("parent").get("link") == "%s_lowerleg" % leg
        o = foot.find("origin")
        self.foot = _transform(_vec(o.get("xyz")), _vec(o.get("rpy")))
        col = links["%s_foot" % leg].find("collision")
        co = col.find("origin")
        self.sphere = _transform(_vec(co.get("xyz") if co is not None else None),
                                 _vec(co.get("rpy") if co is not None else None))
        assert col.find("geometry").find("sphere") is not None

    def limits(self):
        return [lim for (_, _, lim) in self.revolute]

    def fk_and_jacobian(self, q):
        t = np.eye(4)
        origins, axes = [], []
        for (t_origin, axis, _), qi in zip(self.revolute, q):
            t = t @ t_origin
            origins.append(t[:3, 3].copy())
            axes.append(t[:3, :3] @ axis / np.linalg.norm(axis))
            t = t @ _axis_rotation(axis, qi)
        p = (t @ self.foot @ self.sphere)[:3, 3]
        jac = np.column_stack([np.cross(a, p - o) for a, o in zip(axes, origins)])
        return p, jac


@pytest.fixture(scope="module")
def urdf_legs():
    root = ET.parse(URDF).getroot()
    return [UrdfLeg(root, leg) for leg in LEGS]


def _run_kin_dump(lines):
    if not KIN_DUMP.exists():
        pytest.fail("%s is missing: build it with `make build/test/kin_dump` "
                    "(make test-c and make test-py build it)" % KIN_DUMP)
    out = subprocess.run([str(KIN_DUMP)], input="\n".join(lines) + "\n",
                         capture_output=True, text=True, check=True).stdout
    return np.array([[float(v) for v in row.split()] for row in out.strip().splitlines()])


def test_fk_and_jacobian_match_urdf_chain(urdf_legs):
    rng = np.random.default_rng(20240601)
    cases = []
    for n in range(N_CONFIGS):
        leg = n % len(LEGS)
        lim = urdf_legs[leg].limits()
        q = np.array([rng.uniform(lo, hi) for lo, hi in lim], dtype=np.float32).astype(float)
        cases.append((leg, q))
    # The configurations are rounded to float32 first, so both sides see the same q.
    lines = ["%d %.9g %.9g %.9g" % (leg, *q) for leg, q in cases]
    got = _run_kin_dump(lines)
    assert got.shape == (N_CONFIGS, 12)
    worst_p = worst_j = 0.0
    for (leg, q), row in zip(cases, got):
        p, jac = urdf_legs[leg].fk_and_jacobian(q)
        err_p = np.max(np.abs(row[:3] - p))
        err_j = np.max(np.abs(row[3:].reshape(3, 3) - jac))
        worst_p, worst_j = max(worst_p, err_p), max(worst_j, err_j)
        assert err_p < TOL_POS, "leg %s q %s: FK %s vs URDF %s" % (LEGS[leg], q, row[:3], p)
        assert err_j < TOL_JAC, "leg %s q %s: J off by %g" % (LEGS[leg], q, err_j)
    print("worst |dp| %.3g m, worst |dJ| %.3g" % (worst_p, worst_j))


def test_standing_pose_from_urdf_chain(urdf_legs):
    """The URDF chain itself reproduces the docs/reference/hyq.md §5 check value,
    so the comparison above is anchored to the published numbers too."""
    p, _ = urdf_legs[0].fk_and_jacobian(np.array([-0.2, 0.75, -1.5]))
    np.testing.assert_allclose(p, [0.3708, 0.3241, -0.5775], atol=1e-4)
