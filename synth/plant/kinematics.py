"""Symbolic kinematics of the motorcycle tree and its generated numeric code.

Derivation method (Kane's method, assembled numerically):

* sympy derives, for every body, the position of its centre of mass ``p`` and its
  orientation ``R`` (columns: body axes) as functions of the non-ignorable coordinates,
  expressed in the *heading frame* H (the ground frame rotated by the yaw angle, SAE axes:
  x forward, y right, z down).  Because gravity and the flat road are yaw-invariant,
  nothing depends on the ignorable coordinates x, y, yaw and the wheel spin angles.
* From these it derives the partial velocities ``J = ∂v/∂u`` and partial angular
  velocities ``W = ∂ω/∂u`` with respect to the 13 generalised speeds, and the
  velocity-dependent ("bias") accelerations ``a_b = dv/dt|_{u̇=0}`` and
  ``α_b = dω/dt|_{u̇=0}`` (inertial time derivatives, H components).
* The result is printed once (common subexpressions eliminated) as C99 with
  ``double complex`` arithmetic — compiled by the system C compiler into a shared library
  loaded with ctypes — and as plain numpy code (the fallback when no compiler is found or
  ``SYNTH_NO_CC`` is set); both are written to ``<cache>/codegen`` and reused afterwards.
  Complex arithmetic keeps the complex-step derivatives exact.  The generated code is
  geometry-generic: every point of the parameter file and the steering-axis angle are
  arguments, so one generated module serves every parameter set of this layout.

:mod:`synth.plant.model` assembles Kane's equations from these quantities numerically:
``M = Σ m JᵀJ + Wᵀ I W`` and ``f = Σ Jᵀ(F − m a_b) + Wᵀ(T − I α_b − ω × I ω)``.

Generated-code cost: the first call derives and prints the code and compiles it (about
10 s of derivation plus a few seconds of compilation on an idle core; measured 28 s + 19 s
wall on a machine loaded 6× over its two cores); later calls load the cached library
(milliseconds).  The cache key is the content of this file, so editing it regenerates.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import time
from pathlib import Path
from types import ModuleType

#: Non-ignorable coordinates (positions kept in the state).
COORDINATES = ("z", "roll", "pitch", "lean", "twist", "steer", "fork", "swingarm")
#: Generalised speeds (u); rotational ones are the coordinate rates.
SPEEDS = (
    "u_x", "u_y", "u_z", "yaw_rate", "roll_rate", "pitch_rate", "lean_rate",
    "twist_rate", "steer_rate", "fork_rate", "swingarm_rate", "front_spin", "rear_spin",
)
#: Speed index of each coordinate's rate.
COORDINATE_SPEED = {"z": 2, "roll": 4, "pitch": 5, "lean": 6, "twist": 7, "steer": 8,
                    "fork": 9, "swingarm": 10}
#: Bodies with mass, in output order.
BODIES = ("main", "rider", "steer", "fork", "front_wheel", "swingarm", "rear_wheel")
#: Geometry arguments of the generated code (points are [x, z] in the nominal frame).
POINTS = ("p1", "p2", "p3", "p4", "p5", "p6", "p7", "p8", "p9", "p10", "p11", "p14")
GEOMETRY = ("steer_axis_angle",) + tuple(f"{p}{c}" for p in POINTS for c in ("x", "z"))
#: Body → its centre-of-mass point.
BODY_POINT = {"main": "p8", "rider": "p10", "steer": "p3", "fork": "p5",
              "front_wheel": "p6", "swingarm": "p14", "rear_wheel": "p7"}
#: Numbers of generated outputs per body: p(3) R(9) J(3×13) W(3×13) a_b(3) α_b(3).
PER_BODY = 3 + 9 + 39 + 39 + 3 + 3

#: Bump this when the derivation changes (part of the cache key).
KINEMATICS_VERSION = "kin-1"


def cache_dir() -> Path:
    """Cache directory: ``$SYNTH_CACHE_DIR`` or ``~/.cache/synth``."""
    root = os.environ.get("SYNTH_CACHE_DIR") or os.path.join(os.path.expanduser("~"), ".cache", "synth")
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


def _derive():
    """Return (symbols, list of output expressions) of the kinematics."""
    import sympy as sp

    q = sp.symbols("q0:%d" % len(COORDINATES))
    u = sp.symbols("u0:%d" % len(SPEEDS))
    g = sp.symbols("g0:%d" % len(GEOMETRY))
    z, roll, pitch, lean, twist, steer, fork, swing = q
    geo = dict(zip(GEOMETRY, g))
    eps = geo["steer_axis_angle"]

    def point(name):
        return sp.Matrix([geo[name + "x"], 0, geo[name + "z"]])

    def rx(a):
        c, s = sp.cos(a), sp.sin(a)
        return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])

    def ry(a):
        c, s = sp.cos(a), sp.sin(a)
        return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def axis_rotation(axis, a):
        c, s = sp.cos(a), sp.sin(a)
        x, y, w = axis
        skew = sp.Matrix([[0, -w, y], [w, 0, -x], [-y, x, 0]])
        return sp.eye(3) * c + skew * s + (1 - c) * (axis * axis.T)

    ex, ey, ez = sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, 0]), sp.Matrix([0, 0, 1])
    steer_axis = sp.Matrix([sp.sin(eps), 0, sp.cos(eps)])      # pointing down the fork
    twist_axis = sp.Matrix([sp.cos(eps), 0, -sp.sin(eps)])     # ⟂ steer axis, forward

    R_B = rx(roll) * ry(pitch)
    rot_twist = axis_rotation(twist_axis, twist)
    rot_steer = axis_rotation(steer_axis, steer)
    R_R = R_B * rx(lean)
    R_T = R_B * rot_twist
    R_S = R_T * rot_steer
    R_A = R_B * ry(swing)
    origin = sp.Matrix([0, 0, z])

    p2, p9, p11 = point("p2"), point("p9"), point("p11")

    def front(local, sliding):
        shifted = local + (steer_axis * fork if sliding else sp.zeros(3, 1))
        return origin + R_B * (p2 + rot_twist * (rot_steer * (shifted - p2)))

    positions = {
        "main": origin + R_B * point("p8"),
        "rider": origin + R_B * (p9 + rx(lean) * (point("p10") - p9)),
        "steer": front(point("p3"), False),
        "fork": front(point("p5"), True),
        "front_wheel": front(point("p6"), True),
        "swingarm": origin + R_B * (p11 + ry(swing) * (point("p14") - p11)),
        "rear_wheel": origin + R_B * (p11 + ry(swing) * (point("p7") - p11)),
    }
    uy, ux, yaw_rate = u[1], u[0], u[3]
    w_B = ez * yaw_rate + ex * u[4] + rx(roll) * ey * u[5]
    w_T = w_B + R_B * twist_axis * u[7]
    w_S = w_T + R_T * steer_axis * u[8]
    w_A = w_B + R_B * ey * u[10]
    omegas = {
        "main": w_B, "rider": w_B + R_B * ex * u[6], "steer": w_S, "fork": w_S,
        "front_wheel": w_S + R_S * ey * u[11], "swingarm": w_A,
        "rear_wheel": w_A + R_A * ey * u[12],
    }
    frames = {"main": R_B, "rider": R_R, "steer": R_S, "fork": R_S, "front_wheel": R_S,
              "swingarm": R_A, "rear_wheel": R_A}

    qdot = {q[i]: u[COORDINATE_SPEED[name]] for i, name in enumerate(COORDINATES)}

    def rate(expr):
        """Time derivative in H with u̇ = 0 (q̇ from the kinematic equations)."""
        return sum((expr.diff(qi) * qd for qi, qd in qdot.items()), sp.zeros(*expr.shape))

    def cross_z(vec):
        return sp.Matrix([-yaw_rate * vec[1], yaw_rate * vec[0], 0])

    outputs = []
    for body in BODIES:
        p = positions[body]
        v = sp.Matrix([ux, uy, 0]) + rate(p) + cross_z(p)
        w = omegas[body]
        J = v.jacobian(u)
        W = w.jacobian(u)
        a_bias = rate(v) + cross_z(v)
        alpha_bias = rate(w) + cross_z(w)
        outputs += list(p) + list(frames[body]) + list(J) + list(W) + list(a_bias) + list(alpha_bias)
    return q, u, g, outputs


def _reduced():
    import sympy as sp

    q, u, g, outputs = _derive()
    replacements, reduced = sp.cse(outputs, symbols=sp.numbered_symbols("t"), optimizations=None)
    return q, u, g, replacements, reduced


def _numpy_source(q, u, g, replacements, reduced) -> str:
    from sympy.printing.numpy import NumPyPrinter

    printer = NumPyPrinter({"fully_qualified_modules": False, "inline": True})
    lines = [
        "# Generated by synth.plant.kinematics (%s); do not edit." % KINEMATICS_VERSION,
        "from numpy import sin, cos, sqrt, zeros, result_type",
        "N_OUT = %d" % len(reduced),
        "def kinematics(q, u, g):",
        "    (%s,) = q" % ", ".join(str(s) for s in q),
        "    (%s,) = u" % ", ".join(str(s) for s in u),
        "    (%s,) = g" % ", ".join(str(s) for s in g),
        "    out = zeros((N_OUT,) + q0.shape, dtype=result_type(q0, u0))",
    ]
    for sym, expr in replacements:
        lines.append(f"    {sym} = {printer.doprint(expr)}")
    for k, expr in enumerate(reduced):
        if expr != 0:
            lines.append(f"    out[{k}] = {printer.doprint(expr)}")
    lines.append("    return out")
    return "\n".join(lines) + "\n"


def _c_source(q, u, g, replacements, reduced) -> str:
    """The same code in C99 with ``double complex`` (complex-step safe), batch loop inside."""
    import sympy as sp
    from sympy.printing.c import C99CodePrinter

    class ComplexPrinter(C99CodePrinter):
        def _print_Pow(self, expr):
            base, exp = expr.as_base_exp()
            if exp.is_Integer and 0 < exp <= 4:
                return "(" + "*".join([self.parenthesize(base, 100)] * int(exp)) + ")"
            if exp.is_Integer and -4 <= exp < 0:
                return "(1.0/(" + "*".join([self.parenthesize(base, 100)] * int(-exp)) + "))"
            if exp == sp.Rational(1, 2):
                return f"csqrt({self._print(base)})"
            return f"cpow({self._print(base)}, {self._print(exp)})"

    printer = ComplexPrinter({"user_functions": {"sin": "csin", "cos": "ccos", "sqrt": "csqrt"}})
    lines = [
        "/* Generated by synth.plant.kinematics (%s); do not edit. */" % KINEMATICS_VERSION,
        "#include <complex.h>",
        "void kinematics(int nb, const double complex *q, const double complex *u,",
        "                const double *g, double complex *out) {",
        "  for (int b = 0; b < nb; ++b) {",
    ]
    for i, sym in enumerate(q):
        lines.append(f"    const double complex {sym} = q[{i} * nb + b];")
    for i, sym in enumerate(u):
        lines.append(f"    const double complex {sym} = u[{i} * nb + b];")
    for i, sym in enumerate(g):
        lines.append(f"    const double {sym} = g[{i}];")
    for sym, expr in replacements:
        lines.append(f"    const double complex {sym} = {printer.doprint(expr)};")
    for k, expr in enumerate(reduced):
        lines.append(f"    out[{k} * nb + b] = {printer.doprint(expr) if expr != 0 else '0.0'};")
    lines += ["  }", "}"]
    return "\n".join(lines) + "\n"


def _generate_source() -> str:
    return _numpy_source(*_reduced())


def _source_key() -> str:
    """Hash of this file's code (the module docstring excluded, so editing prose does
    not regenerate)."""
    text = Path(__file__).read_text()
    code = text[text.index("from __future__"):]
    return hashlib.sha256(code.encode()).hexdigest()[:12]


_MODULE: ModuleType | None = None


class _CompiledKinematics:
    """ctypes wrapper of the compiled C kinematics with the numpy module's signature."""

    def __init__(self, library_path: Path, n_out: int):
        import ctypes

        import numpy as np

        self._np = np
        self._lib = ctypes.CDLL(str(library_path))
        self._fn = self._lib.kinematics
        self._fn.restype = None
        self.N_OUT = n_out

    def kinematics(self, q, u, g):
        np = self._np
        import ctypes

        batch = q.shape[1:]
        nb = int(np.prod(batch)) if batch else 1
        qc = np.ascontiguousarray(q, dtype=complex).reshape(q.shape[0], nb)
        uc = np.ascontiguousarray(u, dtype=complex).reshape(u.shape[0], nb)
        gc = np.ascontiguousarray(g, dtype=float)
        out = np.empty((self.N_OUT, nb), dtype=complex)
        ptr = ctypes.c_void_p
        self._fn(ctypes.c_int(nb), ptr(qc.ctypes.data), ptr(uc.ctypes.data), ptr(gc.ctypes.data),
                 ptr(out.ctypes.data))
        if not (np.iscomplexobj(q) or np.iscomplexobj(u)):
            out = out.real
        return out.reshape((self.N_OUT,) + batch)


def _compile(c_path: Path, lib_path: Path) -> bool:
    import shutil
    import subprocess

    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        return False
    tmp = lib_path.with_suffix(f".tmp{os.getpid()}.so")
    try:
        subprocess.run([compiler, "-O1", "-shared", "-fPIC", "-std=c99", "-o", str(tmp), str(c_path), "-lm"],
                       check=True, capture_output=True, timeout=600)
    except (OSError, subprocess.SubprocessError):
        return False
    os.replace(tmp, lib_path)
    return True


def generated_module(verbose: bool = False):
    """The generated kinematics (``.kinematics(q, u, g)``, ``.N_OUT``), derived on first use.

    Compiled C (``double complex``, via the system C compiler and ctypes) when a compiler
    is available and ``SYNTH_NO_CC`` is unset, else the generated numpy module; both
    are cached under ``<cache>/codegen`` keyed by this file's content.
    """
    global _MODULE
    if _MODULE is not None:
        return _MODULE
    folder = cache_dir() / "codegen"
    stem = f"kinematics_{KINEMATICS_VERSION}_{_source_key()}"
    py_path, c_path, lib_path = folder / f"{stem}.py", folder / f"{stem}.c", folder / f"{stem}.so"
    if not py_path.exists() or not c_path.exists():
        start = time.perf_counter()
        parts = _reduced()
        folder.mkdir(parents=True, exist_ok=True)
        for path, text in ((py_path, _numpy_source(*parts)), (c_path, _c_source(*parts))):
            tmp = path.with_suffix(f".tmp{os.getpid()}")
            tmp.write_text(text)
            os.replace(tmp, path)
        if verbose:
            print(f"generated {py_path} in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    spec = importlib.util.spec_from_file_location(f"synth_generated_{py_path.stem}", py_path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    _MODULE = module
    if not os.environ.get("SYNTH_NO_CC"):
        if lib_path.exists() or _compile(c_path, lib_path):
            try:
                _MODULE = _CompiledKinematics(lib_path, module.N_OUT)
            except OSError:
                _MODULE = module
    return _MODULE
