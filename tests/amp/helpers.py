"""Scenes and checks shared by the tests of amp_gym.amp."""

from __future__ import annotations

import functools
import json
from typing import Any

import numpy as np

from amp_gym.amp import PrimitiveLibrary, contact_dynamics, split_mode
from amp_gym.contact import friction_generators, stacked_hand_generators
from amp_gym.modes import ContactModes, enumerate_modes
from amp_gym.scene import Scene, scene_from_dict
from amp_gym.tolerances import LP_FEAS_TOL

G = 9.81  # m/s^2, the scenes' default gravity


def box_dict(
    half: tuple[float, float, float] = (0.5, 0.5, 0.5),
    mu: float = 0.5,
    hands: list[dict[str, Any]] | None = None,
    mass: float = 1.0,
) -> dict[str, Any]:
    """A box centred at the origin resting on a table at z = -half_z: 4 corner contacts.

    Contact order (mode strings): c0 (+x, +y), c1 (+x, -y), c2 (-x, +y), c3 (-x, -y);
    every table contact has ``t_x = +x`` (so ``t_y = +y``).
    """
    hx, hy, hz = half
    contacts = [
        {"point": [x, y, -hz], "normal": [0, 0, 1], "tangent": [1, 0, 0], "mu": mu}
        for x in (hx, -hx)
        for y in (hy, -hy)
    ]
    return {
        "name": "box",
        "dim": 3,
        "k": 2,
        "contacts": contacts,
        "hand_contacts": hands or [],
        "mass": mass,
        "com": [0.0, 0.0, 0.0],
    }


def box_scene(**kwargs: Any) -> Scene:
    """:func:`box_dict` as a validated scene."""
    return scene_from_dict(box_dict(**kwargs))


@functools.cache
def _modes_for(key: str) -> ContactModes:
    return enumerate_modes(scene_from_dict(json.loads(key)), cs_method="brute", ss_method="brute")


def modes_of(scene: Scene) -> ContactModes:
    """Brute-force environment modes, cached by contact geometry (hands, μ, mass ignored)."""
    geometry = {
        "dim": scene.dim,
        "k": scene.k,
        "contacts": [
            {"point": c.point.tolist(), "normal": c.normal.tolist(), "tangent": c.tangent.tolist()}
            for c in scene.contacts
        ],
    }
    return _modes_for(json.dumps(geometry, sort_keys=True))


def check_certificates(library: PrimitiveLibrary) -> None:
    """Every feasible primitive's λ solves Problem 7.1, checked in physical units.

    The wrench of the generators is rebuilt from :func:`friction_generators` (hands:
    :func:`stacked_hand_generators`, soft fingers included) with length scale 1 (forces in
    N, moments in N·m about the scene origin), independently of the scaled LP rows: force
    residual <= LP_FEAS_TOL · m‖g‖, moment residual <= LP_FEAS_TOL · m‖g‖ · L; λ >= 0,
    λ = 0 on inactive generators, hand sums <= F_max.
    """
    scene = library.scene
    dyn = contact_dynamics(scene)
    F = dyn.force_scale
    L = scene.length_scale
    k = scene.k
    B = np.vstack(
        [
            *(friction_generators(c, k, 1.0) for c in scene.contacts),
            stacked_hand_generators(scene.hand_contacts, k, 1.0).reshape(-1, scene.d),
        ]
    )
    f = scene.mass * scene.gravity
    r = scene.com
    w = np.array([*f, r[0] * f[1] - r[1] * f[0]]) if scene.dim == 2 else np.r_[f, np.cross(r, f)]
    for p in library.primitives:
        lam = p.forces
        assert lam is not None, p.mode
        cs, ss = split_mode(p.mode)
        active = dyn.active_mask(cs, ss)
        assert np.all(lam >= 0.0), p.mode
        assert np.all(lam[~active] == 0.0), p.mode
        residual = B.T @ lam + w
        assert np.all(np.abs(residual[: scene.dim]) <= LP_FEAS_TOL * F), (p.mode, residual)
        assert np.all(np.abs(residual[scene.dim :]) <= LP_FEAS_TOL * F * L), (p.mode, residual)
        for h, hand in enumerate(scene.hand_contacts):
            if hand.max_normal_force is not None:
                total = float(lam[dyn.hand_columns(h)].sum())
                assert total <= hand.max_normal_force + LP_FEAS_TOL * F, (p.mode, total)


def check_monotone(library: PrimitiveLibrary) -> None:
    """Prop. 7.2 on a result, where it holds exactly.

    ss lattices: feasible v => every u <= v feasible. cs lattice: a feasible cs-mode v
    makes every lower cs-mode u feasible when u has the all-sticking ss-mode (the
    premise of the paper's proof; see amp_gym.amp.amp).
    """
    modes, flags = library.modes, library.feasibility
    for cs, lat in modes.ss.items():
        for v in range(len(lat)):
            if flags.ss[cs][lat.signs[v]]:
                for u in lat.below(v):
                    assert flags.ss[cs][lat.signs[u]], (cs, lat.signs[u], lat.signs[v])
    L_cs = modes.cs
    for v in range(len(L_cs)):
        if not flags.cs[L_cs.signs[v]]:
            continue
        for u in L_cs.below(v):
            cs_u = L_cs.signs[u]
            sticking = "0" * (cs_u.count("0") * modes.k)
            if sticking in modes.ss[cs_u]:
                assert flags.cs[cs_u], (cs_u, L_cs.signs[v])
                assert flags.ss[cs_u][sticking], (cs_u, L_cs.signs[v])
