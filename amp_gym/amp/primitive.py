"""The manipulation primitive: one contact mode with its certificate (AMP §7).

A primitive is a contact mode of the object against its environment, with the hand
contacts sticking (AMP §7), labelled by its mode string ``"cs|ss"`` (DESIGN.md), and
carrying the mode's interior point (a twist that realizes it: its certificate and ranking
key), the lattice rank (its degrees of freedom) and whether it is quasi-statically
feasible (Problem 7.1). A mode without strict rows also carries its velocity subspace, by
which it is ranked instead of its zero certificate (:mod:`amp_gym.amp.subspace`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from amp_gym.scene import HandContact
from amp_gym.types import FloatArray, ModeString, Twist

__all__ = ["Primitive", "describe_mode"]


@dataclass(frozen=True, eq=False)
class Primitive:
    """One contact mode as a manipulation primitive.

    Attributes:
        cs_mode: One ``'0'`` (contacting) / ``'+'`` (separating) per environment contact.
        ss_mode: k characters ``'0'``/``'+'``/``'-'`` per contacting contact.
        hand_contacts: The sticking fingertips the primitive uses.
        certificate: Interior point of the ss lattice element, shape (d,): a physical
            twist ``[v, w]`` in the scene frame (m/s, rad/s) that realizes the mode.
        rank: Dimension of the mode's face in twist space (degrees of freedom).
        feasible: Whether Problem 7.1 has a solution for this mode.
        k: Tangent rows per contact (to read ``ss_mode``).
        forces: Generator weights ``λ`` (N), shape (n_gen,), solving Problem 7.1 (column
            order of :class:`~amp_gym.amp.ContactDynamics`); None when infeasible.
        subspace: For a mode without strict rows (every contact contacting and
            sticking), an orthonormal basis of its velocity set ``V``, shape (d, r), in
            the scene's scaled coordinates ``[v, L w]`` (r = 0: stuck); the mode is ranked
            by ``P_V d`` (:func:`~amp_gym.amp.subspace.ranking_twists`). None for a mode
            with strict rows (ranked by ``certificate``).
    """

    cs_mode: ModeString
    ss_mode: ModeString
    hand_contacts: tuple[HandContact, ...]
    certificate: Twist
    rank: int
    feasible: bool
    k: int
    forces: FloatArray | None = None
    subspace: FloatArray | None = None

    @classmethod
    def _checked(
        cls,
        cs_mode: ModeString,
        ss_mode: ModeString,
        hand_contacts: tuple[HandContact, ...],
        certificate: Twist,
        rank: int,
        feasible: bool,
        k: int,
        forces: FloatArray | None,
        subspace: FloatArray | None,
    ) -> Primitive:
        """The primitive of these fields, set without the frozen ``__init__``'s per-field cost.

        For the library's loop over a scene's feasible modes, whose fields come from the
        lattices and the walk (there is no validation to skip: the class has none).
        """
        primitive = object.__new__(cls)
        values = (cs_mode, ss_mode, hand_contacts, certificate, rank, feasible, k, forces, subspace)
        primitive.__dict__.update(zip(_FIELD_NAMES, values, strict=True))
        return primitive

    @property
    def description(self) -> str:
        """What each contact does, e.g. ``"c0 stick, c1 slide +x, c2 separate, h0 stick"``.

        Built on demand (see :func:`describe_mode`): libraries hold many primitives and
        most are never printed.
        """
        return describe_mode(self.cs_mode, self.ss_mode, self.k, len(self.hand_contacts))

    @property
    def mode(self) -> ModeString:
        """The full mode string ``"cs|ss"``."""
        return f"{self.cs_mode}|{self.ss_mode}"

    def __repr__(self) -> str:
        state = "feasible" if self.feasible else "infeasible"
        return f"Primitive({self.mode!r}, rank={self.rank}, {state}: {self.description})"


#: Primitive's fields in declaration order (the order of :meth:`Primitive._checked`'s arguments).
_FIELD_NAMES = tuple(f.name for f in fields(Primitive))


def describe_mode(cs_mode: ModeString, ss_mode: ModeString, k: int, n_hand: int = 0) -> str:
    """A short human-readable account of what each contact does in a mode.

    Environment contacts are ``c0, c1, …`` in scene order, hand contacts ``h0, h1, …``
    (always sticking). A sliding direction names the signs of the contact's tangent rows:
    for k = 2 the axes ``t_x`` and ``t_y`` of its frame (``"slide +x"``, ``"slide -x+y"``),
    for planar contacts (k = 1) the tangent ``t`` (``"slide +t"``), otherwise the k signs on
    ``u_0 … u_{k-1}`` (``"slide (+0-)"``).

    Args:
        cs_mode: The cs-mode string.
        ss_mode: The ss-mode string.
        k: Tangent rows per contact.
        n_hand: Number of hand contacts.

    Returns:
        E.g. ``"c0 stick, c1 slide +x, c2 separate, h0 stick"``.
    """
    parts: list[str] = []
    pos = 0
    for i, c in enumerate(cs_mode):
        if c == "+":
            parts.append(f"c{i} separate")
            continue
        signs = ss_mode[pos : pos + k]
        pos += k
        if set(signs) <= {"0"}:
            parts.append(f"c{i} stick")
        elif k == 1:
            parts.append(f"c{i} slide {signs}t")
        elif k == 2:
            axes = "".join(f"{s}{a}" for s, a in zip(signs, "xy", strict=True) if s != "0")
            parts.append(f"c{i} slide {axes}")
        else:
            parts.append(f"c{i} slide ({signs})")
    parts.extend(f"h{h} stick" for h in range(n_hand))
    return ", ".join(parts)
