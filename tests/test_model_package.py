"""The model package models/remus100/: the MJCF agrees with the parameter table (geometry,
limits, plugin config), the generator reproduces the shipped files, and the scene on its own --
a plain mj_step, no auv_mj stepping code -- floats neutrally at trim and damps out a push."""

import importlib.util
import math

import mujoco
import numpy as np
import pytest

import auv_mj  # noqa: F401  (registers the plugin)
from auv_mj.model import PLUGIN_INSTANCE
from auv_mj.params import load_params
from auv_mj.paths import MODEL_XML, MODELS_DIR, PACKAGE_DIR, SCENE_XML


def _generator():
    spec = importlib.util.spec_from_file_location("make_torpedo", MODELS_DIR / "make_torpedo.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def model():
    return mujoco.MjModel.from_xml_path(str(SCENE_XML))


def test_package_files_are_present():
    for name in ("remus100.xml", "scene.xml", "assets/hull.obj", "README.md", "LICENSE", "CHANGELOG.md"):
        assert (PACKAGE_DIR / name).is_file(), name
    assert 'file="hull.obj"' in MODEL_XML.read_text() and "vertex=" not in MODEL_XML.read_text()


def test_shipped_files_are_what_the_generator_writes():
    gen, p = _generator(), load_params()
    assert (PACKAGE_DIR / "assets" / "hull.obj").read_text() == gen.hull_obj(p)
    for damping, (vehicle, scene) in gen.VARIANTS.items():
        shipped = (PACKAGE_DIR / vehicle).read_text()
        inertial = next(line.strip().split("<!--")[0] for line in shipped.splitlines() if "<!-- hull -->" in line)
        assert shipped == gen.vehicle_xml(load_params(damping=damping), inertial, damping), vehicle
        if scene != "scene.xml":
            assert (PACKAGE_DIR / scene).read_text() == gen.variant_scene(SCENE_XML.read_text(), damping)


def test_the_sea_trial_package_carries_the_sea_trial_damping():
    """Every entry of models/remus100_sea_trial.toml reaches the variant's plugin config (the
    TOML files read by the independent reference reader), and the rest is the table's."""
    from reference.fossen import load_params as table_params
    variant, base = table_params(damping="sea_trial"), table_params()
    assert variant["Y_vv"] == -1310.0 and base["Y_vv"] == -131.0
    cfgs = []
    for name in ("remus100.xml", "remus100_sea_trial.xml"):
        spec = mujoco.MjSpec.from_file(str(PACKAGE_DIR / name))
        (inst,) = [pl for pl in spec.plugins if pl.name == PLUGIN_INSTANCE]
        cfgs.append(dict(inst.config))
    est, st = cfgs
    assert {k for k in base if variant[k] != base[k]} <= set(est)
    for k in est:
        if k in base:
            assert float(st[k]) == variant[k] and float(est[k]) == base[k], k
        else:
            assert st[k] == est[k], k


def test_geometry_reaches_the_mjcf(model):
    p = load_params()
    for fin in ("rudder_upper", "rudder_lower", "plane_port", "plane_starboard"):
        assert model.body(fin).pos[0] == p["x_fin"]
    assert model.body("gimbal_yaw").pos[0] == p["x_prop"]
    v = np.array([[float(x) for x in line.split()[1:]]
                  for line in (PACKAGE_DIR / "assets" / "hull.obj").read_text().splitlines() if line.startswith("v ")])
    assert v[:, 0].max() - v[:, 0].min() == pytest.approx(p["L"], abs=1e-5)
    assert 2 * np.hypot(v[:, 1], v[:, 2]).max() == pytest.approx(p["D"], abs=1e-5)


def test_limits_and_gravity_reach_the_mjcf(model):
    p = load_params()
    for fin in ("rudder_upper", "rudder_lower", "plane_port", "plane_starboard"):
        np.testing.assert_array_equal(model.actuator(fin).ctrlrange, [-p["fin_max"], p["fin_max"]])
        assert model.joint(fin).range[1] > p["fin_max"]
    np.testing.assert_array_equal(model.actuator("thrust").ctrlrange, [p["thrust_min"], p["thrust_max"]])
    assert model.actuator("thrust").dynprm[0] == p["thrust_tau"]
    for name in ("gimbal_yaw", "gimbal_pitch"):
        lim = p[f"{name}_max"]
        if math.isinf(lim):
            assert not model.jnt_limited[model.joint(name).id] and not model.actuator(name).ctrllimited
        else:
            np.testing.assert_array_equal(model.actuator(name).ctrlrange, [-lim, lim])
    np.testing.assert_array_equal(model.opt.gravity, [0, 0, -p["g"]])


def test_plugin_config_is_the_table():
    p = load_params()
    spec = mujoco.MjSpec.from_file(str(MODEL_XML))
    (inst,) = [pl for pl in spec.plugins if pl.name == PLUGIN_INSTANCE]
    cfg = inst.config
    coefficients = [k for k in cfg if k in p]
    assert len(coefficients) == 10 + 16 + 12          # added mass, damping, lift and fins
    for k in coefficients:
        assert float(cfg[k]) == p[k], k
    assert float(cfg["buoyancy"]) == p["m"] * p["g"] + p["B_minus_W"]
    assert cfg["added_mass"] == "exact" and cfg["damping"] == cfg["lift"] == cfg["restoring"] == "true"


def _speed(d):
    return float(np.linalg.norm(d.qvel[0:3]))


def _push_speed(p, force, duration):
    """Speed after a constant cross-flow force from rest, sway and heave each alone:
    (m - Y_vdot) v' = F - |Y_vv| v|v| gives v = V tanh(t / tc), V = sqrt(F / |Y_vv|),
    tc = (m - Y_vdot) / sqrt(F |Y_vv|) (likewise Z_wdot, Z_ww)."""
    v = [math.sqrt(force / abs(drag)) * math.tanh(duration * math.sqrt(force * abs(drag)) / (p["m"] - added))
         for added, drag in ((p["Y_vdot"], p["Y_vv"]), (p["Z_wdot"], p["Z_ww"]))]
    return math.hypot(*v)


@pytest.mark.parametrize("damping", ["estimated", "sea_trial"])
def test_scene_floats_neutrally_at_trim_and_damps_out_a_push(damping):
    gen = _generator()
    model = mujoco.MjModel.from_xml_path(str(PACKAGE_DIR / gen.VARIANTS[damping][1]))
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key("trim").id)
    z0 = d.qpos[2]
    for _ in range(1000):                      # 2 s untouched
        mujoco.mj_step(model, d)
    assert abs(d.qpos[2] - z0) < 1e-6 and _speed(d) < 1e-6
    hull = model.body("hull").id
    force, steps = 20.0, 500                   # 1 s, 20 N to port and 20 N down, as the viewer's
    d.xfrc_applied[hull] = [0.0, force, -force, 0, 0, 0]
    for _ in range(steps):
        mujoco.mj_step(model, d)
    d.xfrc_applied[hull] = 0
    peak = _speed(d)
    # the push meets the cross-flow drag of the variant's table: within 5 % of the two uncoupled
    # 1-DOF solutions (what they leave out, the roll-sway coupling through zg and the force at
    # the CG rather than the CB, is ~1 %; no drag at all would give 0.43 m/s)
    assert peak == pytest.approx(_push_speed(load_params(damping=damping), force, steps * model.opt.timestep), rel=0.05)
    for _ in range(15000):                     # 30 s released
        mujoco.mj_step(model, d)
    # the cross-flow drag takes most of it in seconds; what is left (the Munk moment turns part
    # of it into surge, where the drag is weak) decays slowly: kinetic energy down below 4 %
    assert _speed(d) < 0.2 * peak


def test_without_the_plugin_the_hull_sinks():
    """The control for the test above: the same scene with the plugin removed is a hull in air."""
    spec = mujoco.MjSpec.from_file(str(SCENE_XML))
    for pl in list(spec.plugins):
        spec.delete(pl)
    spec.body("hull").plugin.active = False
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("trim").id)
    for _ in range(500):
        mujoco.mj_step(m, d)
    assert d.qpos[2] < -10.0 - 1.0
