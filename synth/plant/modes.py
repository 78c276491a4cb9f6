"""Eigenvalues of a linear model and their names, from mode shapes.

Participation shares per state group and a one-to-one assignment of the oscillatory
names (wobble, weave, twist, rider lean, …); see docs/design_notes.md ("Mode names")
for the groups, the rules and the survey that checks them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from synth.errors import ParameterError

#: State groups (a coordinate and its rate; prefixes for families of states).
GROUPS: dict[str, tuple[str, ...]] = {
    "steer": ("steer", "steer_rate"),
    "twist": ("twist", "twist_rate"),
    "frame": ("roll", "roll_rate", "u_y", "yaw_rate"),
    "lean": ("lean", "lean_rate"),
    "bounce": ("z", "u_z"),
    "pitch": ("pitch", "pitch_rate"),
    "fork": ("fork", "fork_rate"),
    "swingarm": ("swingarm", "swingarm_rate"),
    "longitudinal": ("u_x", "front_spin", "rear_spin"),
    "front tyre": ("alpha_front", "gamma_front"),
    "rear tyre": ("alpha_rear", "gamma_rear"),
}
PREFIX_GROUPS = {"compensator": "compensator"}

#: Names given one-to-one to swinging modes: (name, group whose share scores it).
OSCILLATORY_TEMPLATES: tuple[tuple[str, str], ...] = (
    ("wobble", "steer"), ("twist", "twist"), ("weave", "frame"), ("rider lean", "lean"),
    ("bounce", "bounce"), ("pitch", "pitch"), ("front hop", "fork"), ("rear hop", "swingarm"),
)
#: Least participation share of a template's group for the template to be given (below
#: it the mode is not "made of" that coordinate).
MIN_SHARE = 0.1
#: Least frame share of the capsize mode.  Survey: capsize ≥ 0.34 (sl2001) / 0.36
#: (gsxr1000) where it has mixed with the speed mode; the speed mode, its slow neighbour,
#: ≤ 0.33 / 0.29 — a narrow gap: where the two nearly coalesce the split is arbitrary.
CAPSIZE_MIN_SHARE = 1.0 / 3.0
#: A pair swings (is named as an oscillation) if |Im λ| ≥ this (rad/s; a period above
#: 6 s is a drift, e.g. capsize coalescing with the speed mode in a turn) ...
MIN_FREQUENCY = 1.0
#: ... and |Im λ| ≥ this times |Re λ| (ζ ≤ 0.89: it completes a visible cycle).
MIN_CYCLE_RATIO = 0.5
#: The wobble's steering assembly (steer + twist + front-tyre slip shares) participates at
#: least this fraction of the main frame's share; set from the grid survey (module docstring).
FRONT_TO_FRAME = 0.7
_LATERAL = ("steer", "twist", "frame", "lean")
_LATERAL_NAMES = ("wobble", "twist", "weave", "rider lean")
_VERTICAL = ("bounce", "pitch", "fork", "swingarm")
_LEFTOVER = {"steer": "steer", "twist": "twist (other)", "frame": "lateral", "lean": "lean",
             "vertical": "vertical", "front tyre": "tyre relaxation",
             "rear tyre": "tyre relaxation", "compensator": "compensator", "other": "other"}


@dataclass(frozen=True)
class Mode:
    """One eigenvalue: λ (1/s), damped frequency |Im λ| (rad/s), damping ratio, name,
    and the participation share of each state group (sums to 1).

    Parameters
    ----------
    eigenvalue : complex
        λ (1/s).
    name : str
        The mode's name from its shape (weave, wobble, capsize, …).
    shares : dict of str to float
        State group → participation share.
    """

    eigenvalue: complex
    name: str
    shares: dict

    @property
    def frequency(self) -> float:
        return abs(self.eigenvalue.imag)

    @property
    def natural_frequency(self) -> float:
        return abs(self.eigenvalue)

    @property
    def damping_ratio(self) -> float:
        lam = self.eigenvalue
        return float(-lam.real / abs(lam)) if lam != 0 else 0.0

    def as_dict(self) -> dict:
        return {"eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
                "frequency": self.frequency, "natural_frequency": self.natural_frequency,
                "damping_ratio": self.damping_ratio, "name": self.name,
                "shares": {k: round(v, 4) for k, v in self.shares.items()}}


def group_of(state: str) -> str:
    """The group (see the module table) a state belongs to."""
    for group, members in GROUPS.items():
        if state in members:
            return group
    for prefix, group in PREFIX_GROUPS.items():
        if state.startswith(prefix):
            return group
    return "other"


def participation(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(λ, P) with ``P[k, i]`` the normalised participation of state k in mode i."""
    lam, V = np.linalg.eig(A)
    try:
        W = np.linalg.inv(V)                   # rows: left eigenvectors, w_i v_i = 1
    except np.linalg.LinAlgError:              # exactly defective A: nearest inverse
        W = np.linalg.pinv(V)
    P = np.abs(V * W.T)
    return lam, P / P.sum(axis=0, keepdims=True)


def group_shares(P: np.ndarray, state_names: tuple[str, ...]) -> np.ndarray:
    """(n_groups, n_modes) shares summed per group, rows in :func:`group_names` order."""
    names = group_names(state_names)
    rows = np.zeros((len(names), P.shape[1]))
    for k, state in enumerate(state_names):
        rows[names.index(group_of(state))] += P[k]
    return rows


def group_names(state_names: tuple[str, ...]) -> list[str]:
    """Groups present among ``state_names``, in the module table's order."""
    present = {group_of(s) for s in state_names}
    order = list(GROUPS) + list(PREFIX_GROUPS.values()) + ["other"]
    return [g for g in order if g in present]


def swings(lam: complex) -> bool:
    """True if λ is named as an oscillation (see :data:`MIN_FREQUENCY`, :data:`MIN_CYCLE_RATIO`)."""
    return abs(lam.imag) >= max(MIN_FREQUENCY, MIN_CYCLE_RATIO * abs(lam.real))


def _template_scores(lam: np.ndarray, share: dict[str, np.ndarray]) -> tuple[list[str], np.ndarray]:
    """(template names, score matrix templates × modes); −1 marks "not eligible".

    Every name scores its own group's share; eligibility as in the module docstring.
    """
    zero = np.zeros(len(lam))
    oscillating = np.array([swings(complex(l)) for l in lam])
    lateral = sum(share.get(g, zero) for g in _LATERAL)
    vertical = sum(share.get(g, zero) for g in _VERTICAL)
    names, rows = [], []
    for name, group in OSCILLATORY_TEMPLATES:
        if group not in share:
            continue
        own = share[group]
        ok = oscillating & (own >= MIN_SHARE)
        score = own
        if name == "wobble":
            front = own + share.get("twist", zero) + share.get("front tyre", zero)
            ok &= front >= FRONT_TO_FRAME * share.get("frame", zero)
        if group in _VERTICAL:
            ok &= vertical >= lateral
        names.append(name)
        rows.append(np.where(ok, score, -1.0))
    return names, np.array(rows).reshape(len(names), len(lam))


def _assign(lam: np.ndarray, share: dict[str, np.ndarray]) -> dict[int, str]:
    """Mode index → template name, each template at most once (see the module docstring)."""
    names, score = _template_scores(lam, share)
    named: dict[int, str] = {}
    for stage in (_LATERAL_NAMES, None):            # lateral names first, then the rest
        rows_in = [r for r, n in enumerate(names) if (n in _LATERAL_NAMES) == (stage is not None)]
        cols_in = [c for c in range(len(lam)) if c not in named]
        if not rows_in or not cols_in:
            continue
        sub = score[np.ix_(rows_in, cols_in)]
        rows, cols = linear_sum_assignment(-sub)
        named.update({cols_in[c]: names[rows_in[r]] for r, c in zip(rows, cols) if sub[r, c] >= 0.0})
    frame = share.get("frame")
    if frame is not None:
        drifts = [i for i in range(len(lam)) if i not in named and not swings(complex(lam[i]))
                  and frame[i] >= CAPSIZE_MIN_SHARE]
        if drifts:
            named[min(drifts, key=lambda i: abs(lam[i]))] = "capsize"
    return named


def _leftover_name(lam: complex, share: dict[str, float]) -> str:
    merged = {g: v for g, v in share.items() if g not in _VERTICAL}
    merged["vertical"] = sum(share.get(g, 0.0) for g in _VERTICAL)
    group = max(merged, key=merged.get)
    if group == "longitudinal":
        if swings(lam):
            return "longitudinal"
        return "speed" if abs(lam) < 1.0 else "longitudinal slip"
    name = _LEFTOVER[group]
    if name in ("tyre relaxation", "compensator") or swings(lam):
        return name
    return f"{name} (aperiodic)"


def classify(A: np.ndarray, state_names: tuple[str, ...], mass_matrix: np.ndarray | None = None,
             speed_names: tuple[str, ...] | None = None, length: float | None = None) -> list[Mode]:
    """Eigenvalues of ``A`` (one per complex pair, Im λ ≥ 0) with names from mode shapes.

    ``state_names`` label the rows of ``A`` (a closed loop's extra states are named
    ``compensator_*``).  ``mass_matrix``, ``speed_names`` and ``length`` (the former
    kinetic-energy namer's inputs) are accepted so existing callers keep working; the
    participation shares are unit-free and need none of them.  Sorted by decreasing
    damped frequency, then real part.

    Parameters
    ----------
    A : ndarray
        State matrix (n, n) (1/s).
    state_names : tuple of str
        Names of the states (rows of ``A``).
    mass_matrix, speed_names, length : optional
        Accepted for compatibility; not used.

    Returns
    -------
    list of Mode
    """
    del mass_matrix, speed_names, length          # not needed by participation shares
    state_names = tuple(state_names)
    if A.shape != (len(state_names), len(state_names)):
        raise ParameterError(f"classify: A is {A.shape}, but {len(state_names)} state names given")
    lam, P = participation(A)
    keep = [i for i in range(len(lam)) if lam[i].imag >= -1e-9 * max(abs(lam[i]), 1.0)]
    lam, P = lam[keep], P[:, keep]
    groups = group_names(state_names)
    shares = group_shares(P, state_names)
    named = _assign(lam, {g: shares[r] for r, g in enumerate(groups)})
    modes = []
    for i, l in enumerate(lam):
        share = {g: float(shares[r, i]) for r, g in enumerate(groups)}
        name = named.get(i) or _leftover_name(complex(l), share)
        modes.append(Mode(complex(l), name, share))
    modes.sort(key=lambda m: (-m.frequency, m.eigenvalue.real))
    return modes
