"""The openSim activation form (muscle.activationDynamics = openSim, OpenSim's
FirstOrderMuscleActivationDynamics) driving the isometric unit, through fmpy in
Co-Simulation and Model Exchange, against an independent integration here.

With tau scaled by the activation the excitation step has no closed form for the
muscle-tendon force (the activation's own closed forms are in achilles/tests/closed_forms.rs).
The reference integrates docs/model.md section 3 as written (length drive, x1 = 0, alpha = 1):

    b dx2/dt = k1 max(x1 - x2, 0) - F_max a - k2 x2,    F_AT = k1 max(x1 - x2, 0)
    da/dt = (u - a)/tau,  u, a clamped to [a_min, 1],
    tau = tau_act (0.5 + 1.5 a) if u > a else tau_deact/(0.5 + 1.5 a)

from x2(0) = 0, a(0) = a_min, with scipy's solve_ivp (DOP853, rtol 1e-12) - nothing of
the FMU's code. Achieved (of the signal's range): CS within 4.3e-11 for F_AT and 3.9e-12
for a, h = 1e-4 ... 0.05 s (asserted: 1e-9); ME under fmpy's CVode at rtol 1e-10 within
1.5e-9 for F_AT and 3.6e-9 for a (asserted: 1e-8)."""
import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy.integrate import solve_ivp

from conftest import max_relative_error, thesis_presets

# muscle.maxForce's default: gasmed_r + gaslat_r max_isometric_force of the Rajagopal model
F_MAX = 3115.5147540983598 + 1575.0590163934401
TAU_ACT, TAU_DEACT = 0.010, 0.040
OPENSIM = 2  # item of muscle.activationDynamics
EXCITATION = 2  # item of muscle.activeForceSource
STOP = 0.5

V4 = next(p for p in thesis_presets() if p["name"] == "V4_left_plantarflexion")
# (item, b, k1, k2): the FMU's defaults, and the thesis fit with the fastest b/(k1 + k2)
CASES = [(1, 13500.0, 188000.0, 90000.0), (V4["item"], V4["b"], V4["k1"], V4["k2"])]


def clamp(x, a_min):
    return min(max(x, a_min), 1.0)


def reference(t, b, k1, k2, u, a_min):
    """x2 and a at the times t, and F_AT, by solve_ivp of the equations above."""

    def rhs(_, y):
        x2, a = y
        uc, ac = clamp(u, a_min), clamp(a, a_min)
        scale = 0.5 + 1.5 * ac
        tau = TAU_ACT * scale if uc > ac else TAU_DEACT / scale
        tendon = k1 * max(0.0 - x2, 0.0)
        return [(tendon - F_MAX * a - k2 * x2) / b, (uc - ac) / tau]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, a_min], method="DOP853", t_eval=t, rtol=1e-12, atol=1e-16)
    assert sol.success, sol.message
    x2, a = sol.y
    return k1 * np.maximum(-x2, 0.0), a


def start_values(item, u, a_min):
    values = {
        "drive": 2,
        "preset": item,
        "muscle.activeForceSource": EXCITATION,
        "muscle.activationDynamics": OPENSIM,
        "muscle.excitation": u,
    }
    if a_min != 0.01:
        values["muscle.minimumActivation"] = a_min
    return values


@pytest.mark.parametrize("a_min", [0.01, 0.0])
@pytest.mark.parametrize("h", [1e-4, 1e-3, 0.05])
@pytest.mark.parametrize("case", CASES, ids=["custom", "V4_left_plantarflexion"])
def test_isometric_force_after_an_excitation_step_cs(fmu_path, case, h, a_min):
    item, b, k1, k2 = case
    r = simulate_fmu(
        fmu_path,
        stop_time=STOP,
        output_interval=h,
        start_values=start_values(item, 1.0, a_min),
        output=["tendon.force", "muscle.activation"],
    )
    force, a = reference(r["time"], b, k1, k2, 1.0, a_min)
    e_force = max_relative_error(r["tendon.force"], force)
    e_a = max_relative_error(r["muscle.activation"], a)
    print(f"CS openSim form, preset {item}, h {h}, a_min {a_min}: F_AT error {e_force:.2e}, a error {e_a:.2e}")
    assert r["muscle.activation"][0] == a_min
    assert e_force <= 1e-9 and e_a <= 1e-9


@pytest.mark.parametrize("u", [1.0, 0.4])
@pytest.mark.parametrize("case", CASES, ids=["custom", "V4_left_plantarflexion"])
def test_isometric_force_after_an_excitation_step_me(fmu_path, case, u):
    item, b, k1, k2 = case
    r = simulate_fmu(
        fmu_path,
        fmi_type="ModelExchange",
        relative_tolerance=1e-10,
        stop_time=STOP,
        output_interval=1e-3,
        start_values=start_values(item, u, 0.01),
        output=["tendon.force", "muscle.activation"],
    )
    force, a = reference(r["time"], b, k1, k2, u, 0.01)
    e_force = max_relative_error(r["tendon.force"], force)
    e_a = max_relative_error(r["muscle.activation"], a)
    print(f"ME openSim form (CVode, rtol 1e-10), preset {item}, u {u}: F_AT error {e_force:.2e}, a error {e_a:.2e}")
    assert e_force <= 1e-8 and e_a <= 1e-8
