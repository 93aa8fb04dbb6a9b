"""Ray for amp_gym: a local Ray bound to localhost, or a cluster, and work spread as Ray tasks.

:func:`init_ray` (and :func:`ray_session`, its ``with`` form) starts a local Ray bound to
127.0.0.1 or joins a cluster after a short TCP probe of its address; :func:`map_tasks` runs
``fn(item)`` for each item as a Ray task and returns the results in order, each task
building its own env or simulator (docs/tooling.md#parallel).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import os
import socket
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from amp_gym.errors import DependencyNotInstalled, InvalidOption

__all__ = [
    "RAY_INSTALL",
    "MIN_RAY_VERSION",
    "require_ray",
    "init_ray",
    "ray_session",
    "map_tasks",
    "bench_scenes_on_ray",
    "split_evenly",
]

T = TypeVar("T")
R = TypeVar("R")

RAY_INSTALL = 'pip install "amp_gym[ray]"'
#: Ray before 2.54 lets a web page delete jobs through the dashboard (CVE-2026-27482).
MIN_RAY_VERSION = (2, 54)
_CONNECT_TIMEOUT_S = 3.0  # TCP probe of a cluster address
_DEFAULT_PORTS = {"ray": 10001, "": 6379}  # ray:// client port, GCS port


def require_ray(feature: str) -> Any:
    """Import Ray, or fail with the install command.

    Args:
        feature: What needs Ray, for the message (``"--workers"``, ``"--backend rllib"``).

    Returns:
        The ``ray`` module.

    Raises:
        DependencyNotInstalled: Ray is missing (the message names ``pip install
            "amp_gym[ray]"``) or older than :data:`MIN_RAY_VERSION`.
    """
    try:
        import ray
    except ImportError as exc:
        raise DependencyNotInstalled(
            f"{feature} needs Ray ({exc.name or 'ray'} is not installed): run `{RAY_INSTALL}`"
        ) from exc
    version = tuple(int(p) for p in ray.__version__.split(".")[:2] if p.isdigit())
    if version < MIN_RAY_VERSION:
        need = ".".join(map(str, MIN_RAY_VERSION))
        raise DependencyNotInstalled(
            f"{feature} needs Ray >= {need} (installed {ray.__version__}): run `{RAY_INSTALL}`"
        )
    return ray


def init_ray(feature: str, address: str | None = None, num_cpus: int | None = None) -> bool:
    """Start (or join) Ray unless it is running; Ray shuts it down when the process exits.

    Args:
        feature: What needs Ray, for error messages.
        address: A cluster to join (``"auto"``, ``"HOST:PORT"`` or ``"ray://HOST:PORT"``);
            ``None`` reads ``RAY_ADDRESS``, and without it starts a local Ray bound to
            127.0.0.1 without the dashboard.
        num_cpus: CPUs of a local Ray (``None``: all of the machine's); ignored on a
            cluster.

    Returns:
        Whether this call started or joined Ray (False: it was running; it is then used as
        it is, ``address`` and ``num_cpus`` ignored).

    Raises:
        DependencyNotInstalled: Ray is missing or too old.
        InvalidOption: ``address`` cannot be reached (one line, after a short timeout).
    """
    ray = require_ray(feature)
    if ray.is_initialized():
        return False
    address = address or os.environ.get("RAY_ADDRESS") or None
    if address is None:
        _init_local(ray, num_cpus)
    else:
        _init_cluster(ray, address)
    return True


@contextlib.contextmanager
def ray_session(
    feature: str, address: str | None = None, num_cpus: int | None = None
) -> Iterator[Any]:
    """:func:`init_ray` for the duration of a ``with`` block, shut down on exit if started.

    Args:
        feature: What needs Ray, for error messages.
        address: See :func:`init_ray`.
        num_cpus: See :func:`init_ray`.

    Yields:
        The ``ray`` module, initialized.

    Raises:
        DependencyNotInstalled: Ray is missing or too old.
        InvalidOption: ``address`` cannot be reached.
    """
    started = init_ray(feature, address, num_cpus)
    import ray

    try:
        yield ray
    finally:
        if started:
            ray.shutdown()


def map_tasks(fn: Callable[[T], R], items: Sequence[T], num_cpus_per_task: float = 1.0) -> list[R]:
    """``[fn(item) for item in items]``, each call a Ray task, results in item order.

    Ray must be initialized (:func:`ray_session`). ``fn`` and the items are pickled to the
    workers by reference to their modules, so ``fn`` is a module-level function or a
    ``functools.partial`` of one, and the items are plain data (ids, seeds, names).

    Args:
        fn: The function.
        items: Its arguments, one task each.
        num_cpus_per_task: CPUs Ray reserves per task (the local Ray's ``num_cpus`` bounds
            how many run at once).

    Returns:
        The results, in the order of ``items``.
    """
    import ray

    task: Any = ray.remote(num_cpus=num_cpus_per_task, max_retries=0)(_call)
    fn_ref = ray.put(fn)
    return list(ray.get([task.remote(fn_ref, item) for item in items]))


def bench_scenes_on_ray(
    names: Sequence[str], config: Any, workers: int, address: str | None = None
) -> list[Any]:
    """``amp-gym bench`` rows, one Ray task per benchmark scene, in the order of ``names``.

    Each task builds its scene from its name and runs :func:`amp_gym.bench.runner.bench_scene`
    (with the primitive-library columns). The timings of scenes that ran side by side
    include their contention for the cores: compare them with each other, not with a
    serial run.

    Args:
        names: Benchmark scene names.
        config: The :class:`~amp_gym.bench.runner.BenchConfig`.
        workers: CPUs of a local Ray (tasks run at most this many at once).
        address: Ray cluster (else ``RAY_ADDRESS``, else local).

    Raises:
        InvalidOption: ``workers < 1`` or an unreachable ``address``.
    """
    if workers < 1:
        raise InvalidOption(f"--workers: expected a positive integer, got {workers}")
    with ray_session("--workers", address, num_cpus=workers):
        return map_tasks(functools.partial(_bench_one, config=config), list(names))


def _bench_one(name: str, config: Any) -> Any:
    from amp_gym.bench import benchmark_scene
    from amp_gym.bench.runner import amp_columns, bench_scene

    return bench_scene(name, benchmark_scene(name), config, amp_columns)


def split_evenly(items: Sequence[T], n_parts: int) -> list[list[T]]:
    """Contiguous parts of ``items`` whose sizes differ by at most one (no empty part).

    Args:
        items: The items.
        n_parts: Parts wanted (≥ 1); fewer are returned when there are fewer items.

    Raises:
        ValueError: ``n_parts < 1``.
    """
    if n_parts < 1:
        raise ValueError(f"split_evenly: n_parts must be >= 1, got {n_parts}")
    n = min(n_parts, len(items))
    if n == 0:
        return []
    size, extra = divmod(len(items), n)
    parts, start = [], 0
    for i in range(n):
        stop = start + size + (i < extra)
        parts.append(list(items[start:stop]))
        start = stop
    return parts


def _call(fn: Callable[[T], R], item: T) -> R:
    return fn(item)


def _init_local(ray: Any, num_cpus: int | None) -> None:
    """Start a local Ray whose servers listen on 127.0.0.1 only, without the dashboard."""
    from ray._private import ray_constants

    saved = ray_constants.ENABLE_RAY_CLUSTER
    ray_constants.ENABLE_RAY_CLUSTER = False  # node ip = loopback → servers bind 127.0.0.1
    try:
        ray.init(
            address="local",
            num_cpus=num_cpus,
            include_dashboard=False,
            logging_level=logging.WARNING,
            runtime_env={"env_vars": {"PYTHONPATH": _pythonpath()}},
        )
    finally:
        ray_constants.ENABLE_RAY_CLUSTER = saved


def _init_cluster(ray: Any, address: str) -> None:
    """Join the cluster at ``address`` or fail in one line."""
    scheme, _, rest = address.rpartition("://")
    if address != "auto":
        host, _, port_text = rest.rpartition(":")
        if not host:
            host, port_text = rest, str(_DEFAULT_PORTS.get(scheme, 6379))
        try:
            port = int(port_text)
        except ValueError:
            raise InvalidOption(f"--address: expected HOST:PORT, got {address!r}") from None
        try:
            socket.create_connection((host, port), timeout=_CONNECT_TIMEOUT_S).close()
        except OSError as exc:
            raise InvalidOption(
                f"--address: could not connect to Ray at {address!r} ({exc.strerror or exc})"
            ) from None
    try:
        ray.init(address=address, logging_level=logging.WARNING)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InvalidOption(
            f"--address: could not connect to Ray at {address!r} ({first})"
        ) from None


def _pythonpath() -> str:
    """The driver's import path, so that local workers import this checkout of amp_gym."""
    import amp_gym

    root = os.path.dirname(os.path.dirname(os.path.abspath(amp_gym.__file__)))
    rest = os.environ.get("PYTHONPATH", "")
    return root if not rest else root + os.pathsep + rest
