"""One definition per equation: an edit to an equation's function moves `simulate`'s results.

Each mutation edits one equation in a copy of the package and checks that the summaries that
depend on it change. The copies run with numba off (their `jit.njit` is the identity), as
plain Python through the same call graph as the compiled kernel (`frog_env.kernel.builds` clones
the same functions; tests/test_jit.py checks that a compiled kernel follows an edit too):
a compile per mutation would cost ~20 s, plain Python costs well under one.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import frog_env

STROKES = [(0.6, 40.0, 0.1, 0.2)]  # within the leg's reach
# name: (module, text, replacement, summaries that must move)
MUTATIONS = {
    "eq1_drag": (
        "physics.hydrodynamics",
        "scale = rho * drag_coefficient * sin_theta",
        "scale = 1.5 * rho * drag_coefficient * sin_theta",
        ["peak_velocity", "impulse_drag", "joint_work_external"],
    ),
    "eq1_blade_integral": (
        "physics.hydrodynamics",
        "lin = a * omega + k * v_n",
        "lin = 1.2 * a * omega + k * v_n",
        ["peak_velocity", "impulse_drag_rotational", "joint_work_external"],
    ),
    "eq2_translational": (
        "physics.hydrodynamics",
        "return 2.0 * m11 * dv_n",
        "return 3.0 * m11 * dv_n",
        ["peak_velocity", "impulse_added_mass_translational"],
    ),
    "eq2_rotational": (
        "physics.hydrodynamics",
        "return 2.0 * (v_l * omega * m22 + domega * m61)",
        "return 3.0 * (v_l * omega * m22 + domega * m61)",
        ["peak_velocity", "impulse_added_mass_rotational"],
    ),
    "eq2_coefficients": (
        "physics.hydrodynamics",
        "        rho * np.pi * sin2 * i0,",
        "        1.3 * rho * np.pi * sin2 * i0,",
        ["peak_velocity", "impulse_added_mass_translational"],
    ),
    "foot_width_moments": (
        "physics.hydrodynamics",
        "i1 = c * c * (a * a + 2.0 * a * b + 3.0 * b * b) * (1.0 / 12.0)",
        "i1 = 1.2 * c * c * (a * a + 2.0 * a * b + 3.0 * b * b) * (1.0 / 12.0)",
        ["impulse_added_mass_rotational", "joint_work_external"],
    ),
    "body_drag": (
        "physics.hydrodynamics",
        "return -0.5 * rho * frontal_area",
        "return -1.0 * rho * frontal_area",
        ["impulse_body_drag", "glide_velocity"],
    ),
    "equation_of_motion": (
        "kernel.dynamics",
        "return (thrust_at_rest + drag) * (1.0 / (body_inertia(p) + feet_added_mass))",
        "return (thrust_at_rest + drag) * (1.0 / (1.2 * body_inertia(p) + feet_added_mass))",
        ["peak_velocity", "distance"],
    ),
    "body_inertia": (
        "kernel.dynamics",
        "return p.body_mass * (1.0 + p.body_added_mass_coefficient)",
        "return p.body_mass * (1.5 + p.body_added_mass_coefficient)",
        ["peak_velocity", "distance"],
    ),
    "joint_moments_internal": (
        "physics.leg",
        "internal_ankle = inertial(3, px, py)",
        "internal_ankle = 2.0 * inertial(3, px, py)",
        ["joint_work_internal", "joint_work"],
    ),
    "joint_moments_external": (
        "physics.leg",
        "external_hip = -water(n_foot, q_foot, c3, s3, px, py, 0.0, 0.0)",
        "external_hip = -1.1 * water(n_foot, q_foot, c3, s3, px, py, 0.0, 0.0)",
        ["joint_work_external", "joint_work"],
    ),
    "segment_loads": (
        "physics.hydrodynamics",
        "added = rho * np.pi * radius * radius",
        "added = 2.0 * rho * np.pi * radius * radius",
        ["joint_work_hydrodynamic"],
    ),
    "foot_translation": (
        "physics.kinematics",
        "return trans * sech2_u, ",
        "return 1.1 * trans * sech2_u, ",
        ["peak_velocity", "joint_work"],
    ),
    "foot_travel": (
        "physics.kinematics",
        "return 0.5 * amplitude(trans, duration) * (tanh_u + TANH_HALF_PI)",
        "return 0.6 * amplitude(trans, duration) * (tanh_u + TANH_HALF_PI)",
        ["leg_extension_max", "joint_work"],
    ),
    "foot_rotation": (
        "physics.kinematics",
        "return theta, rot * sech2_s, ",
        "return theta, 1.1 * rot * sech2_s, ",
        ["peak_velocity", "impulse_rotational"],
    ),
    "deceleration_pct": (
        "kernel.outputs",
        "return 100.0 * (peak - glide) / peak",
        "return 90.0 * (peak - glide) / peak",
        ["deceleration_pct"],
    ),
    "com_work": (
        "kernel.work",
        "return net_force_impulse / duration * distance",
        "return 1.1 * net_force_impulse / duration * distance",
        ["com_work", "efficiency"],
    ),
    "efficiency": (
        "kernel.work",
        "return com_work / joint_work if",
        "return 1.1 * com_work / joint_work if",
        ["efficiency"],
    ),
    "eq1_feet": (
        "kernel.dynamics",
        "return p.foot_drag_coefficient * p.drag_feet / 2.0",
        "return 1.1 * p.foot_drag_coefficient * p.drag_feet / 2.0",
        ["peak_velocity", "impulse_drag", "joint_work_external"],
    ),
    "lateral_velocity": (
        "physics.kinematics",
        "return lateral_ratio * aft",
        "return (lateral_ratio + 0.05) * aft",
        ["impulse_added_mass_rotational", "joint_work"],
    ),
    "thrust_parts": (
        "physics.hydrodynamics",
        "        drag + added_mass,\n        drag,\n",
        "        1.1 * drag + added_mass,\n        drag,\n",
        ["impulse_total", "peak_thrust", "impulse_second_half"],
    ),
    "segment_motion": (
        "physics.leg",
        "r * (-alpha * sin_phi - w * w * cos_phi),",
        "1.1 * r * (-alpha * sin_phi - w * w * cos_phi),",
        ["joint_work_internal", "joint_work_hydrodynamic"],
    ),
}

# numba off: the copies' decorators return the plain functions.
IDENTITY_JIT = """
prange = range


def disabled():
    return True


def njit(func=None, **options):
    return func if func is not None else (lambda f: f)


def thread_count():
    return 1
"""

RUN = """
import importlib, json, sys
sys.path.insert(0, sys.argv[1])
# Package data (the shipped config) is found through the name frog_env: the unmutated copy.
sys.modules["frog_env"] = importlib.import_module(sys.argv[2])
out = {}
for name in sys.argv[2:]:
    package = importlib.import_module(name)
    model = package.load_model()
    out[name] = [model.simulate(*stroke, series=False).summary() for stroke in STROKES]
print(json.dumps(out))
""".replace("STROKES", repr(STROKES))


def _copy(root: Path, name: str, module=None, text=None, replacement=None):
    """The package as `name` under root, its jit the identity (and no ahead-of-time
    kernels) and one edit applied."""
    target = root / name
    shutil.copytree(
        Path(frog_env.__file__).parent,
        target,
        ignore=shutil.ignore_patterns("__pycache__", "_precompiled*"),
    )
    (target / "compile" / "jit.py").write_text(IDENTITY_JIT)
    if module is not None:
        path = target.joinpath(*module.split(".")).with_suffix(".py")
        source = path.read_text()
        assert source.count(text) == 1, (module, text)
        path.write_text(source.replace(text, replacement))


@pytest.fixture(scope="module")
def mutated_results(tmp_path_factory):
    root = tmp_path_factory.mktemp("mutations")
    _copy(root, "frog_unmutated")
    for name, (module, text, replacement, _) in MUTATIONS.items():
        _copy(root, f"frog_{name}", module, text, replacement)
    names = ["frog_unmutated", *(f"frog_{name}" for name in MUTATIONS)]
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    out = subprocess.run(
        [sys.executable, "-c", RUN, str(root), *names],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(out)


def test_the_uncompiled_copy_is_the_compiled_model(mutated_results, model):
    """The plain-Python run reproduces the compiled kernel (to rounding)."""
    for stroke, plain in zip(STROKES, mutated_results["frog_unmutated"], strict=True):
        compiled = model.simulate(*stroke, series=False).summary()
        for key, value in compiled.items():
            assert plain[key] == pytest.approx(value, rel=1e-12, abs=1e-15), key


@pytest.mark.parametrize("mutation", list(MUTATIONS))
def test_an_edited_equation_moves_the_results(mutated_results, mutation):
    fields = MUTATIONS[mutation][3]
    for base, mutated in zip(
        mutated_results["frog_unmutated"], mutated_results[f"frog_{mutation}"], strict=True
    ):
        for field in fields:
            change = abs(mutated[field] - base[field]) / max(abs(base[field]), 1e-12)
            assert change > 1e-4, (mutation, field, base[field], mutated[field])
