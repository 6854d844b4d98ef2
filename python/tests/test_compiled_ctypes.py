"""Compiled parts from a C shared library through ctypes (no numba): a prototype's declared
signature checked, a bare pointer trusted, the same bits on every backend, agreement with the
built-in parts. Needs a C compiler (`cc`); skips with a message without one."""

from __future__ import annotations

import ctypes
import shutil
import subprocess

import numpy as np
import pytest

import mppi
from conftest import settings

SOURCE = r"""
#include <stdint.h>

/* The built-in double_integrator in float32: v += a dt, p += v dt. */
void step(const float *x, const float *u, float *x_next, int64_t n, float dt, const float *params) {
    for (int64_t k = 0; k < n; k++) {
        for (int64_t axis = 0; axis < 2; axis++) {
            float v = x[(2 + axis) * n + k] + u[axis * n + k] * dt;
            x_next[(2 + axis) * n + k] = v;
            x_next[axis * n + k] = x[axis * n + k] + v * dt;
        }
    }
}

/* params = [gx, gy, weight]: weight * |p - g|^2, as the built-in terminal_goal. */
void goal(const float *x, float *acc, int64_t n, const float *params) {
    for (int64_t k = 0; k < n; k++) {
        float dx = x[k] - params[0], dy = x[n + k] - params[1];
        acc[k] += params[2] * (dx * dx + dy * dy);
    }
}
"""

INTEGRATOR = {"noise_sigma": [1.0, 1.0], "control_min": [-2.0, -2.0], "control_max": [2.0, 2.0], "samples": 200}
F = ctypes.POINTER(ctypes.c_float)
STEP = ctypes.CFUNCTYPE(None, F, F, F, ctypes.c_int64, ctypes.c_float, F)
TERMINAL = ctypes.CFUNCTYPE(None, F, F, ctypes.c_int64, F)


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        pytest.skip("no C compiler (cc): the ctypes library is not built")
    folder = tmp_path_factory.mktemp("compiled")
    (folder / "parts.c").write_text(SOURCE)
    # -ffp-contract=off: no fused multiply-add, so the C step rounds as the built-in one does.
    subprocess.run([cc, "-O2", "-ffp-contract=off", "-shared", "-fPIC", "-o", str(folder / "parts.so"),
                    str(folder / "parts.c")], check=True)
    return ctypes.CDLL(str(folder / "parts.so"))


def prototypes(lib):
    """The library's functions with their declared signatures (ctypes' own way)."""
    step, goal = lib.step, lib.goal
    step.argtypes, step.restype = [F, F, F, ctypes.c_int64, ctypes.c_float, F], None
    goal.argtypes, goal.restype = [F, F, ctypes.c_int64, F], None
    return step, goal


def pointer(f) -> int:
    value = ctypes.cast(f, ctypes.c_void_p).value
    assert value is not None
    return value


def reports(ctrl: mppi.Controller, solves: int = 3):
    x = np.zeros(4, dtype=np.float32)
    out = []
    for k in range(solves):
        r = ctrl.solve(x, time=0.1 * k)
        out.append((r.optimal.tobytes(), r.rollout_costs.tobytes(), r.weights.tobytes()))
        x = r.trajectory[1]
    return out


def test_a_c_library_through_ctypes(library):
    step, goal = prototypes(library)
    forms = {
        "ctypes": (step, goal),
        "ctypes.c_void_p": (ctypes.c_void_p(pointer(step)), ctypes.c_void_p(pointer(goal))),
        "prototype": (STEP(pointer(step)), TERMINAL(pointer(goal))),
    }
    runs = {}
    for name, (s, g) in forms.items():
        for backend in ({"kind": "serial", "chunk": 3}, {"kind": "rayon", "threads": 2, "chunk": 64},
                        {"kind": "spin", "threads": 2, "chunk": 7}):
            dynamics = mppi.Dynamics(s, state_dim=4, control_dim=2)
            cost = mppi.Cost(terminal=g, params=[1.0, 0.5, 10.0], name="goal")
            assert dynamics.compiled == cost.compiled == ("ctypes.c_void_p" if name == "ctypes.c_void_p" else "ctypes")
            ctrl = mppi.Controller(settings(**INTEGRATOR), dynamics, [cost], backend=backend)
            assert ctrl.backend == backend["kind"]
            runs[name, backend["kind"]] = reports(ctrl)
    first = next(iter(runs.values()))
    assert all(run == first for run in runs.values()), "the same bits for every form and backend"
    built_in = mppi.Controller(settings(**INTEGRATOR), {"kind": "double_integrator"},
                               [{"kind": "terminal_goal", "goal": [1.0, 0.5], "weight": 10.0}])
    r = built_in.solve(np.zeros(4))
    np.testing.assert_allclose(np.frombuffer(first[0][1], dtype=np.float32), r.rollout_costs, rtol=1e-4, atol=1e-4)


def test_a_ctypes_prototype_declaring_another_signature_is_refused(library):
    step, goal = prototypes(library)
    wrong = library.goal
    wrong.argtypes, wrong.restype = [F, F, ctypes.c_int32, F], None
    with pytest.raises(TypeError, match=r"Cost terminal: a compiled function must be `void terminal\(const float \*x, "
                                        r"float \*acc, int64_t n, const float \*params\)`; the ctypes prototype "
                                        r"declares `void \(float \*, float \*, int32_t, float \*\)`"):
        mppi.Cost(terminal=wrong)
    returning = ctypes.CFUNCTYPE(ctypes.c_double, F, F, F, ctypes.c_int64, ctypes.c_float, F)(pointer(step))
    with pytest.raises(TypeError, match=r"declares `double \(float \*"):
        mppi.Dynamics(returning, state_dim=4, control_dim=2)
