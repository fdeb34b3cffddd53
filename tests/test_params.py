"""The parameter table, its validation, and the model carrying it exactly."""

import re

import mujoco
import numpy as np
import pytest

import auv_mj
from auv_mj.model import build_model
from auv_mj.params import added_mass_matrix, defaults, load_params, rigid_body_matrix
from auv_mj.paths import MODEL_XML


def totals_about_cb(model):
    """Mass, CG (FRD) and inertia about the CB (FRD) of the whole vehicle at the reference pose."""
    data = mujoco.MjData(model)
    data.qpos[0:7] = [0, 0, 0, 1, 0, 0, 0]
    mujoco.mj_kinematics(model, data)
    mass, first, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    for b in range(1, model.nbody):
        mb, c = model.body_mass[b], data.xipos[b]
        R = data.ximat[b].reshape(3, 3)
        mass += mb
        first += mb * c
        inertia += R @ np.diag(model.body_inertia[b]) @ R.T + mb * (c @ c * np.eye(3) - np.outer(c, c))
    T = np.diag([1.0, -1.0, -1.0])
    return mass, T @ (first / mass), T @ inertia @ T


@pytest.mark.parametrize("source", ["shipped_xml", "built"])
def test_assembled_model_totals_the_table(source):
    p = load_params()
    model = mujoco.MjModel.from_xml_path(str(MODEL_XML)) if source == "shipped_xml" else build_model(p)
    mass, cg, inertia = totals_about_cb(model)
    assert mass == pytest.approx(p["m"], rel=1e-9)
    np.testing.assert_allclose(cg, [p["xg"], p["yg"], p["zg"]], atol=1e-9)
    np.testing.assert_allclose(inertia, np.diag([p["Ixx"], p["Iyy"], p["Izz"]]), atol=1e-8)


def test_overridden_rigid_body_values_reach_the_model():
    p = load_params({"m": 35.0, "zg": 0.03, "Iyy": 4.0, "Izz": 4.0})
    mass, cg, inertia = totals_about_cb(build_model(p))
    assert mass == pytest.approx(35.0, rel=1e-12)
    assert cg[2] == pytest.approx(0.03, abs=1e-12)
    assert inertia[1, 1] == pytest.approx(4.0, abs=1e-10)


@pytest.mark.parametrize("with_added_mass", [False, True])
def test_mujoco_mass_matrix_is_the_fossen_rigid_body_matrix(with_added_mass):
    """MuJoCo's joint-space inertia on the free joint is Fossen's M_RB, plus M_A when the plugin
    carries the added mass (it adds it there: models/README.md)."""
    veh = auv_mj.Vehicle(effects={"added_mass": with_added_mass})
    phys = veh.physics()
    M = np.zeros((phys.model.nv, phys.model.nv))
    mujoco.mj_fullM(phys.model, phys.data, M)
    T6 = np.diag([1, -1, -1, 1, -1, -1.0])
    expected = rigid_body_matrix(veh.params) + (added_mass_matrix(veh.params) if with_added_mass else 0)
    np.testing.assert_allclose(T6 @ M[:6, :6] @ T6, expected, atol=1e-9)


def test_params_mapping_holds_every_table_entry_and_overrides():
    veh = auv_mj.Vehicle(params={"B_minus_W": 2.0, "X_uu": -2.0})
    # the table's entries, plus the gimbal limits derived from the thruster kind
    assert set(veh.params) == set(defaults()) | {"gimbal_yaw_max", "gimbal_pitch_max"}
    assert veh.params["gimbal_yaw_max"] == veh.params["gimbal_pitch_max"] == veh.params["tilt_max"]
    az = auv_mj.Vehicle(thruster="azimuthing").params
    assert az["gimbal_yaw_max"] == float("inf") and az["gimbal_pitch_max"] == pytest.approx(np.pi / 2)
    assert veh.params["B_minus_W"] == 2.0 and veh.params["X_uu"] == -2.0
    assert veh.params["m"] == 30.48 and veh.params["Y_vdot"] == -35.5
    with pytest.raises(TypeError):
        veh.params["m"] = 1.0          # read-only


def test_the_sea_trial_damping_replaces_its_entries_only():
    """Vehicle(damping="sea_trial") is the table with models/remus100_sea_trial.toml's entries
    (both read by the independent reference reader), overrides applied on top."""
    from reference.fossen import load_params as table_params
    want, base = table_params(damping="sea_trial"), table_params()
    assert {k for k in base if want[k] != base[k]} == {"Y_vv", "Z_ww", "N_rr", "M_qq", "K_pp", "K_pdot"}
    st = auv_mj.Vehicle(damping="sea_trial", params={"Y_vv": -500.0}).params
    for k in want:
        assert st[k] == (-500.0 if k == "Y_vv" else want[k]), k
    with pytest.raises(ValueError, match="damping"):
        auv_mj.Vehicle(damping="wet")


@pytest.mark.parametrize("text, needle", [
    ('Q_zz = { value = -1.0, unit = "kg", source = "x", doc = "y" }\n', "Q_zz"),
    ('Y_vv = { value = "big", unit = "kg/m", source = "x", doc = "y" }\n', "Y_vv.value"),
    ('Y_vv = { value = nan, unit = "kg/m", source = "x", doc = "y" }\n', "Y_vv.value"),
    ('K_pdot = { value = 5.0, unit = "kg m^2", source = "x", doc = "y" }\n', "K_pdot"),
])
def test_a_broken_variant_file_is_named_with_its_entry(text, needle, tmp_path, monkeypatch, capsys):
    """vehicle.damping = "sea_trial" with a broken models/remus100_sea_trial.toml: exit 2 naming
    that file and the entry, not the scenario or a --set."""
    from auv_mj import params
    from auv_mj.cli import main
    bad = tmp_path / "remus100_sea_trial.toml"
    bad.write_text(text)
    monkeypatch.setitem(params.DAMPING, "sea_trial", bad)
    assert main(["run", "--set", "vehicle.damping=sea_trial", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and needle in err and "Traceback" not in err and "--set" not in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("override, name", [
    ({"not_a_param": 1.0}, "not_a_param"),
    ({"m": 0.0}, "m"),
    ({"m": -3.0}, "m"),
    ({"Ixx": -0.1}, "Ixx"),
    ({"Izz": 0.0}, "Izz"),
    ({"Y_vdot": 50.0}, "Y_vdot"),                 # M_A no longer positive semi-definite
    ({"Y_rdot": 2.0}, "Y_rdot"),                  # M_A not symmetric (N_vdot stays 1.93)
    ({"Ixx": 0.01}, "Ixx"),                       # less than m zg^2: CG inertia negative
    ({"m": float("nan")}, "m"),
    ({"X_uu": "big"}, "X_uu"),
    ({"m": 0.5}, "m"),                            # lighter than the appendages
    ({"X_uu": 1.62}, "X_uu"),                     # drag feeding the motion (sign flipped)
    ({"N_rr": 9.4}, "N_rr"),
    ({"Y_v": 1.0}, "Y_v"),                        # linear damping alike
])
def test_bad_parameters_raise_value_error_naming_them(override, name):
    with pytest.raises(ValueError, match=repr(name)):
        auv_mj.Vehicle(params=override)


def test_unknown_effect_and_added_mass_mode_are_rejected():
    with pytest.raises(ValueError, match="drag"):
        auv_mj.Vehicle(effects={"drag": False})
    with pytest.raises(ValueError, match="lagging"):
        auv_mj.Vehicle(added_mass="lagging")


def test_models_readme_lists_the_table():
    """models/remus100/README.md's parameter table agrees with remus100.toml, row by row."""
    from auv_mj.params import table
    from auv_mj.paths import MODELS_DIR
    rows = {}
    for line in (MODELS_DIR / "remus100" / "README.md").read_text().splitlines():
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        if len(cells) == 5 and cells[0].startswith("`"):
            rows[cells[0].strip("`")] = cells
    for name, entry in table().items():
        assert name in rows, name
        assert float(rows[name][1]) == pytest.approx(entry["value"], rel=1e-5), name
        assert rows[name][2] == entry["unit"], name
