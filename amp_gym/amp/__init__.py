"""Quasi-static feasibility (Problem 7.1), AMP (Alg. 5), full mode (Alg. 4), primitive library.

Entry point: :func:`generate_primitives` (one scene, its hand contacts) and
:func:`generate_libraries` (several candidate hand-contact sets, modes enumerated once).
Hand contacts are sticking (AMP §7); forces are in newtons, wrenches length-scaled as in
:mod:`amp_gym.amp.dynamics`.
"""

from __future__ import annotations

from amp_gym.amp.amp import amp, amp_ss
from amp_gym.amp.dynamics import (
    ContactDynamics,
    SceneDynamics,
    contact_dynamics,
    gravity_wrench,
    split_mode,
)
from amp_gym.amp.feasibility import ModeFeasibility
from amp_gym.amp.full_mode import full_mode
from amp_gym.amp.library import (
    ALGORITHMS,
    FeasiblePrimitives,
    PrimitiveArrays,
    PrimitiveLibrary,
    generate_libraries,
    generate_primitives,
    primitive_arrays,
    rank_by_sign_distance,
    rank_by_velocity,
    sign_distance,
    velocity_score,
)
from amp_gym.amp.lp import (
    SOLVER_CACHE,
    CachedFeasibilitySolver,
    FeasibilityResult,
    FeasibilitySolver,
    SolverCache,
    UncachedFeasibilitySolver,
    make_solver,
    solve_feasibility,
)
from amp_gym.amp.primitive import Primitive, describe_mode
from amp_gym.amp.subspace import is_subspace_mode, ranking_twists, velocity_subspace

__all__ = [
    # library (entry points)
    "generate_primitives",
    "generate_libraries",
    "PrimitiveLibrary",
    "FeasiblePrimitives",
    "PrimitiveArrays",
    "primitive_arrays",
    "Primitive",
    "ALGORITHMS",
    "describe_mode",
    # ranking (AMP §7)
    "rank_by_velocity",
    "rank_by_sign_distance",
    "velocity_score",
    "sign_distance",
    # modes whose velocity set is a subspace (ranked by P_V d)
    "is_subspace_mode",
    "velocity_subspace",
    "ranking_twists",
    # lattice walks
    "amp",
    "amp_ss",
    "full_mode",
    "ModeFeasibility",
    # Problem 7.1
    "ContactDynamics",
    "contact_dynamics",
    "SceneDynamics",
    "gravity_wrench",
    "split_mode",
    "FeasibilityResult",
    "FeasibilitySolver",
    "CachedFeasibilitySolver",
    "UncachedFeasibilitySolver",
    "make_solver",
    "solve_feasibility",
    "SolverCache",
    "SOLVER_CACHE",
]
