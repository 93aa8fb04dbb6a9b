"""Contact-mode enumeration: cs-modes (Alg. 1), ss-modes (Alg. 3, Alg. 2), brute force.

Conventions are DESIGN.md's: a cs-mode has one ``'0'``/``'+'`` per contact; an ss-mode
has k ``'0'``/``'+'``/``'-'`` per contacting contact; elements of every lattice are sorted
by sign string.
"""

from __future__ import annotations

from amp_gym.modes.brute import enumerate_cs_brute, enumerate_ss_brute
from amp_gym.modes.cs_hull import enumerate_cs_hull
from amp_gym.modes.enumerate import (
    CS_METHODS,
    SS_METHODS,
    ContactModes,
    enumerate_cs_modes,
    enumerate_modes,
    enumerate_ss_all,
    enumerate_ss_modes,
)
from amp_gym.modes.lattice import Lattice, covers_from_signs
from amp_gym.modes.preprocess import (
    ReducedRows,
    lift_affine,
    null_space,
    preprocess_rows,
    row_space,
    zero_noise_rows,
)
from amp_gym.modes.signs import sign_leq, sign_vector
from amp_gym.modes.ss_arrangement import enumerate_ss_arrangement
from amp_gym.modes.ss_zonotope import enumerate_ss_zonotope

__all__ = [
    # entry points
    "enumerate_modes",
    "enumerate_cs_modes",
    "enumerate_ss_modes",
    "enumerate_ss_all",
    "ContactModes",
    "CS_METHODS",
    "SS_METHODS",
    # algorithms
    "enumerate_cs_hull",
    "enumerate_ss_arrangement",
    "enumerate_ss_zonotope",
    # oracle
    "enumerate_cs_brute",
    "enumerate_ss_brute",
    # lattice and signs
    "Lattice",
    "covers_from_signs",
    "sign_vector",
    "sign_leq",
    # preprocessing (Alg. 6)
    "preprocess_rows",
    "zero_noise_rows",
    "ReducedRows",
    "row_space",
    "null_space",
    "lift_affine",
]
