"""Numerical tolerances of the math packages, each named for the decision it makes.

No other threshold literal appears in ``amp_gym.contact``, ``amp_gym.modes`` or
``amp_gym.amp`` (``tests/test_tolerances.py`` greps for them); every tolerance is relative
to a named scale (row, velocity or force scale) stated beside it, and the snapping
tolerances fix the project's answer for near-degenerate input
(docs/algorithms.md#tolerances).
"""

from __future__ import annotations

#: ``|row · v| <= SIGN_TOL * ‖row‖ * ‖v‖``  ⇒  the sign is ``'0'``.
SIGN_TOL = 1e-6

#: Singular values ``<= RANK_TOL * σ_max`` count as zero (numerical rank, null spaces,
#: column-space projection of Alg. 6). Relative to the largest singular value. A face's
#: zero rows are scaled to unit length first (the scale is then 1, ``σ_max >= 1``) and
#: ``σ <= RANK_TOL`` counts as zero: the face's rank (``modes.preprocess.face_dims``) and
#: the null space its existence LP works in. A row whose restriction to a subspace (e.g.
#: ``Null(N_c)``) has norm ``<= RANK_TOL`` times its own norm vanishes there.
RANK_TOL = 1e-6

#: Two unit rows ``a, b`` are parallel when ``‖a - b‖ <= PARALLEL_TOL`` (anti-parallel
#: when ``‖a + b‖ <= PARALLEL_TOL``); rows are normalized first, so this is relative.
PARALLEL_TOL = 1e-6

#: A contact mode with no strict row (every contact contacting and sticking) has the linear
#: subspace ``V`` as its velocity set and is ranked for a desired twist ``d`` by the
#: projection ``P_V d`` (``amp_gym.amp.subspace``); it has no twist aligned with ``d`` (ranks
#: 0, leaves the slot empty) when ``‖P_V d‖ <= SUBSPACE_ALIGN_TOL * ‖d‖``. Relative to the
#: velocity scale ``‖d‖`` (scaled coordinates ``[v, L w]``), at the level of ``SIGN_TOL``:
#: a part of ``d`` in ``V`` that small is the round-off of a ``d`` orthogonal to ``V`` (a
#: slide along a pivot edge) or of rows snapped to ``V``'s complement (``RANK_TOL``).
SUBSPACE_ALIGN_TOL = 1e-6

#: A row is a zero row when its norm is ``<= ZERO_ROW_TOL`` times the largest row norm.
ZERO_ROW_TOL = 1e-9

#: The existence rule, one for every enumerator (``modes.interior``): a sign vector is a
#: face (a mode) iff the largest margin ``t`` with ``s_i row_i · v >= t ‖row_i‖`` on its
#: non-zero rows, ``‖v‖_∞ <= 1``, v in the numerical null space of its zero rows (unit
#: rows, ``RANK_TOL``; first those every face shares, e.g. ``N_c``), exceeds this, and the
#: optimal twist reads the sign vector under ``SIGN_TOL``. Cheap check first: an
#: algorithm's own interior point certifies its face when it reads the sign vector and its
#: margin, lowered by its distance bound to that null space, exceeds this; only the other
#: candidates get the LP (``certify_faces``; the oracle's ``realizing_point``). Absolute,
#: because ``t`` is already relative to row norms and ``v`` is bounded by 1.
INTERIOR_MARGIN = 1e-5

#: Equality residual and bound violation accepted on a claimed solution of Problem 7.1,
#: relative to the force scale ``mass * ‖g‖``.
LP_FEAS_TOL = 1e-7

#: A unit vector has zero length when its input norm is ``<= ZERO_VECTOR_TOL`` (absolute,
#: in the input's units: scene files give normals in arbitrary positive scale).
ZERO_VECTOR_TOL = 1e-12

#: A contact point read from the simulator within ``CONTACT_SNAP_TOL * size`` of a vertex
#: (else an edge) of the object's known geometry is moved onto it (``amp_gym.sim.contacts.
#: snap_points``; ``size`` = the object's largest extent, m). Relative to that size:
#: 3e-4 m for a 15 cm carton, 1e-4 m for a 5 cm box. It exceeds what is left of the
#: simulator's offsets from the exact configuration once the object's pose relative to
#: face-on-face bodies is snapped (``snap_pose``, bounded by the simulator's own
#: ``SUPPORT_TOL``): round-off, and the ~2e-5 m of penetration where no face pair fixes
#: the pose; and it stays well below the 1 mm at which ``MERGE_DISTANCE`` merges contacts.
#: A flush scene is thus enumerated as the exactly degenerate configuration it comes from.
CONTACT_SNAP_TOL = 2e-3

#: Single shooting, the knots after the start (``amp_gym.control.consistency``): a moved
#: row of the mode breaks it when it is beyond ``KNOT_SIGN_TOL * ‖row‖ * ‖v‖`` on the
#: wrong side: a ``0`` row beyond it in either direction, a ``+`` row below minus it (a
#: ``-`` row above it). Coarser than ``SIGN_TOL``: the held twist comes from a QP solved
#: to HiGHS's primal feasibility tolerance (1e-7, absolute, in m/s), about 1e-6 of a
#: primitive's twist, and its strict rows may start with margins of that order.
KNOT_SIGN_TOL = 1e-4

#: Single shooting: a contacting contact stays on its face while its gap to the face's
#: plane and its distance outside the face's polygon are at most ``KNOT_GAP_TOL * L``
#: (``L`` the scene's length scale); a separating one penetrates below ``-KNOT_GAP_TOL * L``.
#: The scenes' points are snapped to 1e-6 m and the plans are exact rigid motions, so a
#: contact that stays on its surface is within about 1e-5 of ``L``.
KNOT_GAP_TOL = 1e-3

#: Single shooting: a vertex of the object on an environment face within
#: ``KNOT_EDGE_REACH * L`` of the face's boundary (``L`` the scene's length scale; 2.5 mm
#: for the 20 cm book) may continue past that boundary as a point of the environment
#: under the object face (the table edge under a book corner), instead of cutting the
#: plan where it crosses. It is the reach of the fingers that execute the plan: a
#: force-limited fingertip dragging an object by friction lags its target by the force
#: over the constraint's stiffness (about 1.2 mm for the book on the table) and static
#: friction holds the object there once the target stops, so a plan cut exactly at the
#: edge leaves the corner that short of it, and the next plan, cut at the edge again,
#: moves it by a few hundredths of a mm. Within the reach the two contact sets differ
#: only in where along the face the support is (by at most the reach); the mode's rows
#: are the same plane's.
KNOT_EDGE_REACH = 2e-2

#: Single shooting: knots whose moved scenes (points in m, unit normals and tangents,
#: gravity in m/s², the twist in m/s and rad/s) agree to within this, absolute, share one
#: verdict. Far below every tolerance that decides a verdict (``SIGN_TOL``,
#: ``LP_FEAS_TOL``), it only absorbs round-off: a QP twist's 1e-18 rad/s of stray turn
#: makes every knot of a translation a new scene to the last bit.
KNOT_SAME_SCENE = 1e-12

#: Alg. 3 colouring: an insertion whose colouring no arrangement realizes is coloured
#: again at ``COLOURING_REFINE`` times its tolerance, down to ``COLOURING_FINEST_TOL``
#: (relative; unit rows and rays): far above round-off on the rays, far below
#: ``INTERIOR_MARGIN`` (``amp_gym.modes.ss_arrangement``).
COLOURING_REFINE = 1e-2
#: The finest of those colouring tolerances (relative, as ``SIGN_TOL``).
COLOURING_FINEST_TOL = 1e-12

#: DAQP fast path of Problem 7.1 (``amp_gym.amp.lp``): the primal tolerance asked of its
#: projection, absolute in the scaled LP's units; well below ``LP_FEAS_TOL``, to which
#: every answer is then verified.
DAQP_PRIMAL_TOL = 1e-10
