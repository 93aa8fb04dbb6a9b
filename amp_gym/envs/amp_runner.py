"""The per-step AMP pipeline of an env: world -> snapped scene -> contact modes -> libraries.

:class:`AmpRunner` reads the object-frame environment scene from a
:class:`~amp_gym.sim.World`, enumerates its contact modes once and runs AMP (Alg. 5) for
every free fingertip placement it is given (each placement's sticking fingertips as hand
contacts), timing each stage. Scenes are snapped to a grid before AMP (points and normals to 1e-6, gravity to 1e-4 of
its magnitude), so AMP's answer is a function of the snapped scene. That makes the
optional memo cache (``amp_cache=True``: identical snapped scenes reuse their modes and
libraries) exact: a cached answer is the answer AMP would compute again. For the same
reason :meth:`AmpRunner.stands_alone` always keeps its answers per snapped scene: an object
resting on its environment gives the same object-frame scene step after step.
"""

from __future__ import annotations

import json
import time
import warnings
from collections import OrderedDict
from collections.abc import Sequence
from typing import Any, cast

import numpy as np

from amp_gym.amp import PrimitiveLibrary, contact_dynamics, generate_libraries, solve_feasibility
from amp_gym.errors import AmpGymError
from amp_gym.modes import ContactModes, enumerate_modes
from amp_gym.scene import HandContact, Scene, make_contacts, make_scene, scene_to_dict
from amp_gym.sim import Placement, World, combined_friction
from amp_gym.types import FloatArray

__all__ = ["AmpRunner", "snap_gravity"]

_POINT_DECIMALS = 6  # m: contact points and normals snapped to 1e-6
_GRAVITY_DECIMALS = 4  # gravity direction snapped to 1e-4 (relative to ‖g‖)
_CACHE_SIZE = 256  # snapped scenes kept by the memo cache


class AmpRunner:
    """Scene reading and AMP for an env, with per-stage timing and an optional memo cache.

    Args:
        cs_method: cs-mode enumeration method (``"hull"`` or ``"brute"``).
        ss_method: ss-mode enumeration method (``"arrangement"``, ``"zonotope"``, ``"brute"``).
        cache: Reuse modes and libraries of identical snapped scenes (module docstring).
        model_mass: Mass (kg) AMP assumes, or None for the simulator's.
        model_fingertip_friction: Fingertip lateral friction AMP assumes, or None for the
            simulator's (the contact's coefficient is its product with the object's).
        lp_backend: Problem 7.1 back end (:func:`~amp_gym.amp.generate_primitives`):
            ``"daqp"`` (DAQP first, HiGHS when its answer fails its check) or ``"highs"``;
            the flags are the same, DAQP is faster.

    Attributes:
        timing_ms: Time of the last :meth:`run` per stage: ``"contacts"`` (reading the
            scene), ``"enumeration"``, ``"amp"`` (Problem 7.1 and the lattice walks),
            ``"slots"`` (ranking and filling).
        n_cache_hits: Libraries served from the cache (cumulative).
        n_fallbacks: Scenes on which the configured cs method raised an unexpected
            exception and the brute-force oracle enumerated them instead (cumulative;
            each one also raises a ``RuntimeWarning`` with the scene's JSON).
        n_stands_alone_hits: :meth:`stands_alone` answers reused for an identical snapped
            scene (cumulative).
    """

    def __init__(
        self,
        cs_method: str = "hull",
        ss_method: str = "arrangement",
        cache: bool = False,
        model_mass: float | None = None,
        model_fingertip_friction: float | None = None,
        lp_backend: str = "daqp",
    ) -> None:
        self.cs_method = cs_method
        self.lp_backend = lp_backend
        self.ss_method = ss_method
        self.cache = cache
        self.model_mass = model_mass
        self.model_fingertip_friction = model_fingertip_friction
        self.timing_ms: dict[str, float] = {}
        self.n_cache_hits = 0
        self.n_fallbacks = 0
        self.n_stands_alone_hits = 0
        self._stands_alone: OrderedDict[bytes, bool] = OrderedDict()
        self._modes: OrderedDict[bytes, ContactModes] = OrderedDict()
        self._libraries: OrderedDict[bytes, PrimitiveLibrary] = OrderedDict()

    # ------------------------------------------------------------------ scene

    def read_scene(self, world: World) -> Scene:
        """The snapped environment scene (no hand contacts), object frame.

        Raises:
            SceneError: The world's state makes no valid scene (e.g. NaN).
        """
        scene = world.scene(hand_contacts=())
        contacts = make_contacts(  # tangents derived again from the snapped normals
            _snap_rows([c.point for c in scene.contacts]),
            _snap_rows([c.normal for c in scene.contacts]),
            [c.mu for c in scene.contacts],
        )
        return make_scene(
            contacts,
            name=scene.name,
            k=scene.k,
            mass=scene.mass if self.model_mass is None else float(self.model_mass),
            com=np.round(scene.com, _POINT_DECIMALS) + 0.0,
            gravity=snap_gravity(scene.gravity),
        )

    def stands_alone(self, world: World) -> bool:
        """Whether the object can rest on its environment contacts alone, now.

        Problem 7.1 (AMP's quasi-static model) for :meth:`read_scene`'s scene, without
        hand contacts, in the mode where every environment contact sticks: some contact
        forces in the friction cones balance gravity. False without environment contacts.
        The answer is a function of the snapped scene, so it is kept per scene (the key
        of the library memo without hand contacts, which holds every value Problem 7.1
        reads; the latest 256 scenes) and reused when the same scene comes again.

        Raises:
            SceneError: The world's state makes no valid scene (e.g. NaN).
        """
        scene = self.read_scene(world)
        if scene.n_contacts == 0:
            return False
        key = _library_key(scene, ())
        known = self._stands_alone.get(key)
        if known is not None:
            self._stands_alone.move_to_end(key)
            self.n_stands_alone_hits += 1
            return known
        sticking = "0" * (scene.k * scene.n_contacts)
        answer = solve_feasibility(contact_dynamics(scene), "0" * scene.n_contacts, sticking)
        self._remember(self._stands_alone, key, bool(answer.feasible))
        return bool(answer.feasible)

    def hand_contacts(self, world: World, placement: Placement) -> tuple[HandContact, ...]:
        """A placement's hand contacts with the model's friction and the force limits."""
        hands = world.placement_hand_contacts(placement)
        if self.model_fingertip_friction is None:
            return hands
        mu = combined_friction(world.lateral_friction("object"), self.model_fingertip_friction)
        # the world's hand contacts carry the fingertips' force limits (never None)
        forces = [cast(float, h.max_normal_force) for h in hands]
        gammas = [h.torsional_friction for h in hands]
        return placement.hand_contacts([mu] * placement.n_fingers, forces, gammas)

    # ------------------------------------------------------------------ AMP

    def run(
        self, world: World, placements: Sequence[Placement]
    ) -> tuple[Scene, ContactModes, dict[str, PrimitiveLibrary]]:
        """Read the scene and generate one library per placement (modes enumerated once).

        Args:
            world: The world.
            placements: Free placements to run AMP for (object frame).

        Returns:
            ``(scene, modes, libraries)``: the environment scene, its contact modes, and
            placement name -> library.
        """
        t0 = time.perf_counter()
        scene = self.read_scene(world)
        hands = [self.hand_contacts(world, p) for p in placements]
        t1 = time.perf_counter()
        modes = self._enumerate(scene)
        t2 = time.perf_counter()
        libraries: dict[str, PrimitiveLibrary] = {}
        todo: list[int] = []
        keys: list[bytes] = []
        for i, (placement, hand) in enumerate(zip(placements, hands, strict=True)):
            if not self.cache:  # no memo: no key to build
                todo.append(i)
                continue
            key = _library_key(scene, hand)
            keys.append(key)
            if key in self._libraries:
                self._libraries.move_to_end(key)
                libraries[placement.name] = self._libraries[key]
                self.n_cache_hits += 1
            else:
                todo.append(i)
        if todo:
            fresh = generate_libraries(
                scene, [hands[i] for i in todo], modes=modes, lp_backend=self.lp_backend
            )
            for i, lib in zip(todo, fresh, strict=True):
                libraries[placements[i].name] = lib
                if self.cache:
                    self._remember(self._libraries, keys[i], lib)
        t3 = time.perf_counter()
        self.timing_ms = {
            "contacts": 1e3 * (t1 - t0),
            "enumeration": 1e3 * (t2 - t1),
            "amp": 1e3 * (t3 - t2),
        }
        return scene, modes, libraries

    def _enumerate(self, scene: Scene) -> ContactModes:
        key = _modes_key(scene)
        if self.cache and key in self._modes:
            self._modes.move_to_end(key)
            return self._modes[key]
        try:
            modes = enumerate_modes(scene, cs_method=self.cs_method, ss_method=self.ss_method)
        except AmpGymError:
            raise
        except Exception as error:  # noqa: BLE001 -- a bug in a fast method: use the oracle
            # An env step must not die mid-training on a bug in the fast method, but the
            # bug must not pass silently either: warn, count, and answer with the oracle.
            self.n_fallbacks += 1
            warnings.warn(
                f"cs method {self.cs_method!r} raised {type(error).__name__}: {error}; the "
                f"brute-force oracle enumerated this scene instead (scene: "
                f"{json.dumps(scene_to_dict(scene))})",
                RuntimeWarning,
                stacklevel=2,
            )
            modes = enumerate_modes(scene, cs_method="brute", ss_method=self.ss_method)
        if self.cache:
            self._remember(self._modes, key, modes)
        return modes

    @staticmethod
    def _remember(store: OrderedDict[bytes, Any], key: bytes, value: Any) -> None:
        store[key] = value
        while len(store) > _CACHE_SIZE:
            store.popitem(last=False)


def snap_gravity(gravity: FloatArray) -> FloatArray:
    """Gravity with its direction snapped to the grid of :meth:`AmpRunner.read_scene`.

    Args:
        gravity: Shape (3,) (or (2,)), any frame (m/s²).

    Returns:
        The same magnitude, direction rounded to 1e-4 per component.
    """
    g = np.asarray(gravity, dtype=np.float64)
    g_norm = float(np.linalg.norm(g))
    if g_norm == 0.0:
        return g.copy()
    return np.round(g / g_norm, _GRAVITY_DECIMALS) * g_norm + 0.0


# --------------------------------------------------------------------------- helpers


def _snap_rows(vectors: Sequence[FloatArray]) -> FloatArray:
    """3-vectors rounded to the scene grid (1e-6), shape (n, 3), without -0.0."""
    return np.round(np.array(vectors, dtype=np.float64).reshape(-1, 3), _POINT_DECIMALS) + 0.0


def _modes_key(scene: Scene) -> bytes:
    parts = [np.array([scene.k, scene.n_contacts], dtype=np.float64)]
    parts += [np.concatenate([c.point, c.normal]) for c in scene.contacts]
    return np.concatenate(parts).tobytes()


def _library_key(scene: Scene, hands: Sequence[HandContact]) -> bytes:
    parts = [np.frombuffer(_modes_key(scene), dtype=np.float64)]
    parts.append(np.array([c.mu for c in scene.contacts], dtype=np.float64))
    parts.append(np.array([scene.mass, *scene.com, *scene.gravity], dtype=np.float64))
    for h in hands:
        limit = -1.0 if h.max_normal_force is None else h.max_normal_force
        values = [*h.point, *h.normal, *h.tangent, h.mu, limit, h.torsional_friction]
        parts.append(np.array(values, dtype=np.float64))
    return np.concatenate(parts).tobytes()
