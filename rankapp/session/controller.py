"""SessionController: the one API every front end (TUI, headless, study) drives.

The controller owns a PreferenceLearner in discrete mode over a domain's dataset features,
the session's event log, a render cache and a robot backend. Every operation is a logged
event; the state is a pure function of ``session.json`` plus ``events.jsonl``, so resuming
is replaying. Rendering runs in a background thread (:meth:`start_previews`) and playback in
:meth:`run_play`, which front ends call from a worker: no call on the controller blocks on
either.
"""

from __future__ import annotations

import copy
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rankapp import __version__
from rankapp.errors import UserError
from rankapp.session.events import EVENTS_FILE, EventLog, LogRead, now_iso, time_spent
from rankapp.session.ids import default_session_ids, validate_session_id
from rankapp.session.learner_cache import CACHE_EVERY, LearnerCache
from rankapp.session.playback import Playback
from rankapp.session.previews import Previews
from rankapp.session.replay import (
    EVENT_TYPES,
    Op,
    ReplayError,
    before_last_tell,
    rebuild,
    replay_events,
)
from rankapp.session.store import (
    CONFIG_FILE,
    DEFAULT_SESSIONS_DIR,
    LOG_FORMAT,
    read_session,
    record_log_holds,
    session_dir,
    write_config,
)
from rankapp.storage import (
    Claim,
    FolderLock,
    check_real_folder,
    checkpoint,
    claim_folder,
    claim_unique,
    ensure_folder,
    fsync_dir,
)

if TYPE_CHECKING:
    from rankapp.backends.base import RobotBackend
    from rankapp.domains import Dataset, Domain
    from rankapp.learning import PreferenceLearner

DEFAULT_LEARNER_OPTIONS: dict[str, float] = {"beta": 10.0, "sigma0": 0.5}
#: learner options a session written before they were recorded was run with: such a session
#: replays with these (the random-walk moves of rankapp 0.3.0 before the independence moves;
#: the tempering at once, on the evidence 0.7, before the tempering by steps; the pool drawn
#: at CMA-ES's mean, 30 candidates for IG and a widening up to 5x, before the pool's centre
#: followed the belief; IG at the belief's own rationality and the widening's power 2,
#: before IG followed the user's consistency)
RECORDED_SINCE: dict[str, str | float | None] = {
    "move_kernel": "rwm", "temper_step": None, "temper_evidence": 0.7,
    "center_pull": 0.0, "ig_pool": 30, "spread_max": 5.0,
    "ig_consistency": 0.0, "spread_power": 2.0}
DEFAULT_RENDER_ROOT = Path("renders")
#: events after which session.json records how far the log goes (see store.read_session)
STATE_EVENTS = frozenset({"start", "resume", "ranking", "undo", "skip", "favorite", "end"})


@dataclass(frozen=True, eq=False)
class SessionQuery:
    """The query on screen: ``items`` are dataset indices in shown order."""

    round: int  # 1-based: the number this ranking will have once submitted
    items: tuple[int, ...]
    features: np.ndarray = field(repr=False)  # (query_size, d)
    trajectories: np.ndarray = field(repr=False)  # (query_size, T, J)
    index: int = 0  # 0-based count of queries drawn before it (skips included)


@dataclass(frozen=True, eq=False)
class PlayRequest:
    """What :meth:`SessionController.run_play` needs to play one trajectory."""

    item: int
    trajectory: np.ndarray = field(repr=False)  # (T, J)
    rate_hz: float
    preview: Path | None  # its GIF when rendered, else None


def compatibility_problems(config: dict[str, Any], dataset: Dataset) -> list[str]:
    """Why a session's log may not replay here: other data, features or rankapp version."""
    problems = []
    if config.get("dataset_fingerprint") != dataset.fingerprint:
        problems.append(f"dataset fingerprint {config.get('dataset_fingerprint')} "
                        f"!= current {dataset.fingerprint}")
    if config.get("feature_fingerprint") != dataset.feature_fingerprint:
        problems.append(f"feature fingerprint {config.get('feature_fingerprint')} "
                        f"!= current {dataset.feature_fingerprint}")
    if config.get("rankapp_version") != __version__:
        problems.append(f"written by rankapp {config.get('rankapp_version')}, "
                        f"this is {__version__}")
    return problems


def recorded_learner(learner_options: dict[str, Any] | None) -> dict[str, Any]:
    """A new session's ``learner`` entry: beta, sigma0 and the learner options, with the
    current default of each of :data:`RECORDED_SINCE` written out, so the session replays
    with the moves it was run with after a later default changes."""
    from rankapp.learning.presets import LearnerConfig

    learner = {**DEFAULT_LEARNER_OPTIONS, **(learner_options or {})}
    defaults = LearnerConfig()
    learner["options"] = {**{k: getattr(defaults, k) for k in RECORDED_SINCE},
                          **(learner.get("options") or {})}
    return learner


def new_learner(config: dict[str, Any], dataset: Dataset) -> PreferenceLearner:
    """A fresh PreferenceLearner for a session's config, over the dataset's features."""
    from rankapp.learning import PreferenceLearner

    opts = {**DEFAULT_LEARNER_OPTIONS, **config.get("learner", {})}
    opts["options"] = {**RECORDED_SINCE, **(opts.get("options") or {})}
    try:
        return PreferenceLearner(
            dim=int(dataset.features.shape[1]),
            sampler=config["sampler"],
            query_size=int(config["query_size"]),
            seed=int(config["seed"]),
            candidates=dataset.features,
            **opts,
        )
    except ValueError as exc:  # a configuration the learner refuses, e.g. cmaes with 2 items
        raise UserError(f"sampler {config['sampler']!r}: {exc}") from None


def check_sampler(name: str) -> str:
    """``name`` if it is a query sampler of rankapp.learning, else a UserError naming them."""
    from rankapp.learning import SAMPLERS

    if name not in SAMPLERS:
        raise UserError(f"unknown sampler {name!r}: choose one of {', '.join(SAMPLERS)}")
    return name


def load_dataset(config: dict[str, Any]) -> tuple[Domain, Dataset]:
    """The (domain, dataset) a session's config names."""
    from rankapp.domains import get_domain
    from rankapp.domains import load_dataset as open_dataset

    domain = get_domain(config["domain"])
    name = config.get("dataset")
    return domain, open_dataset(domain, None if name in (None, "shipped", "memory") else name)


class SessionController:
    """Create with :meth:`create`, reopen with :meth:`resume`; see docs/contracts.md."""

    def __init__(
        self,
        folder: Path,
        config: dict[str, Any],
        log: LogRead,
        lock: FolderLock,
        *,
        warnings: Sequence[str] = (),
        force: bool = False,
        backend: str = "null",
        render: bool | None = None,
        render_root: Path | None = None,
        backend_options: dict[str, Any] | None = None,
        progress: Callable[[int, int], None] | None = None,
    ) -> None:
        self.dir = Path(folder)
        self.id = self.dir.name
        self.config = config
        self.warnings: list[str] = list(warnings)
        self._lock = lock  # held by the caller already: every read was made under it
        self._log = EventLog(self.dir / EVENTS_FILE)
        self._ended = False
        try:
            self._setup(log, force, backend, render, render_root, backend_options, progress)
        except BaseException as exc:  # the session stays closed: let go of it
            self._log.close()
            self._lock.release()
            if getattr(self, "playback", None) is not None:
                self.playback.close()
            if isinstance(exc, ReplayError):
                hint = "repair the log" if force else "pass --force to resume anyway"
                raise UserError(f"session {self.id!r}: {exc}; {hint}") from None
            raise

    def _setup(self, log: LogRead, force: bool, backend: str, render: bool | None,
               render_root: Path | None, backend_options: dict[str, Any] | None,
               progress: Callable[[int, int], None] | None) -> None:
        config = self.config
        #: Seconds spent in earlier runs of this session (its clock goes on across resumes).
        self.seconds_before = time_spent(log.events)
        self.domain, self.dataset = load_dataset(config)
        self.task: str = config["task"]
        self._force = force
        self._check_compatible()
        enabled = bool(config.get("render", True) if render is None else render)
        self.previews = Previews(self.domain, self.task, enabled,
                                 Path(render_root) if render_root else DEFAULT_RENDER_ROOT)
        # an unknown backend or a bad option fails here, before anything else
        self.playback: Playback | None = Playback(self.domain, backend, backend_options)
        #: learner states beside the log, checked against it (see session/learner_cache.py)
        # (not with --force: a forced replay may apply rankings by position)
        self.cache = LearnerCache(self.dir, config, self.dataset, self._new_learner,
                                  enabled=not force)
        cached = None
        if log.events and self.cache.enabled:
            self.cache.remove_temp_files()
            cached = partial(self.cache.load, events=log.events)
        state = replay_events(log.events, self._new_learner, force=force, progress=progress,
                              n_items=len(self.dataset), cached=cached)
        self.warnings.extend(state.warnings)
        self._learner = state.learner
        self._ops: list[Op] = state.ops
        self._favorite: int | None = state.favorite
        self._snapshots: list[tuple[int, PreferenceLearner]] = state.snapshots  # see ReplayState
        #: operations of this resume restored from the cache (0: all replayed)
        self.cached_ops = state.cached
        self.cache.tells_since = sum(1 for op in state.ops[state.cached:] if op.kind == "tell")
        if state.cached:
            self.cache.loaded_is_current(self._snapshots)
        self._log.open(log)
        self._query = self._make_query()

    # ---------------------------------------------------------------- construction
    @classmethod
    def create(
        cls,
        sessions_dir: Path | str = DEFAULT_SESSIONS_DIR,
        domain: str | None = None,
        task: str | None = None,
        sampler: str = "cmaes-ig",
        seed: int = 0,
        participant: str = "P01",
        query_size: int = 3,
        backend: str = "null",
        session_id: str | None = None,
        render: bool = True,
        extra: dict[str, Any] | None = None,
        *,
        dataset: str | None = None,
        learner_options: dict[str, Any] | None = None,
        render_root: Path | None = None,
        backend_options: dict[str, Any] | None = None,
    ) -> SessionController:
        """Start a new session folder and show its first query (logged)."""
        from rankapp.domains import default_domain, get_domain
        from rankapp.domains import load_dataset as open_dataset

        sessions_dir = Path(sessions_dir)
        dom = default_domain() if domain is None else get_domain(domain)
        task = dom.tasks[0] if task is None else task
        if task not in dom.tasks:
            raise UserError(f"unknown task {task!r} for {dom.name}: choose one of "
                            f"{', '.join(dom.tasks)}")
        check_sampler(sampler)
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise UserError(f"seed must be a whole number 0 or more, got {seed!r}")
        ds = open_dataset(dom, dataset)
        if not 2 <= int(query_size) <= len(ds):
            raise UserError(f"query size must be between 2 and {len(ds)}, got {query_size}")
        if session_id is not None:
            validate_session_id(session_id)
        config = {
            "id": session_id,
            "domain": dom.name,
            "task": task,
            "sampler": sampler,
            "seed": int(seed),
            "participant": str(participant),
            "query_size": int(query_size),
            "dataset": ds.name,
            "dataset_fingerprint": ds.fingerprint,
            "feature_fingerprint": ds.feature_fingerprint,
            "feature_method": ds.feature_method,
            "dataset_size": len(ds),
            "feature_dim": int(ds.features.shape[1]),
            "learner": recorded_learner(learner_options),
            "render": bool(render),
            "rankapp_version": __version__,
            "created": now_iso(),
            "extra": dict(extra or {}),
            "log_format": LOG_FORMAT,
        }
        ensure_folder(sessions_dir, "--sessions-dir")
        if session_id is None:  # the first free one of base, base-2, ... (mkdir is the claim)
            claim = claim_unique(sessions_dir, default_session_ids(participant, dom.name, task))
        else:
            claim = claim_folder(sessions_dir, session_id)
        config["id"] = claim.folder.name
        try:  # we hold the lock of a folder we made: nothing else writes here
            ctl = cls._start(claim, config, backend=backend, render=render,
                             render_root=render_root, backend_options=backend_options)
        except BaseException:
            claim.abandon()  # removes only what this process wrote
            raise
        return ctl

    @classmethod
    def _start(cls, claim: Claim, config: dict[str, Any], **options: object
               ) -> SessionController:
        """Write the new session's files into its claimed folder and log its start."""
        folder = claim.folder
        claim.wrote(EVENTS_FILE)
        claim.wrote(CONFIG_FILE)
        write_config(folder, config)  # fsyncs the folder: the names are durable
        fsync_dir(folder.parent)
        checkpoint("session:config-written")
        ctl = cls(folder, config, LogRead(exists=False), claim.lock, **options)
        try:
            ctl.log_event("start", backend=options.get("backend", "null"))
        except BaseException:
            ctl._log.close()
            raise
        ctl._log_query()
        return ctl

    @classmethod
    def resume(
        cls,
        sessions_dir: Path | str,
        session_id: str,
        force: bool = False,
        backend: str = "null",
        *,
        render: bool | None = None,
        render_root: Path | None = None,
        backend_options: dict[str, Any] | None = None,
        progress: Callable[[int, int], None] | None = None,
    ) -> SessionController:
        """Reopen a session by replaying its log; the pending query is shown (logged) again.

        A torn last line is skipped and reported in :attr:`warnings`. A log written with
        another dataset, features or rankapp version is refused unless ``force``.
        ``progress(done, total)`` is called during the replay (for a progress bar).
        """
        folder = session_dir(Path(sessions_dir), session_id)
        check_real_folder(folder)
        if not folder.is_dir():
            raise UserError(f"no session {session_id!r} in {sessions_dir}: see "
                            "`rankapp sessions list`")
        if not (folder / CONFIG_FILE).exists():  # write nothing (not even .lock) into it
            read_session(folder)  # the one-line "damaged" error
        checkpoint("session:before-resume-lock")
        lock = FolderLock(folder).acquire()  # first: everything below is read under it
        try:
            checkpoint("session:resume-locked")
            read = read_session(folder, force=force)
        except BaseException:
            lock.release()
            raise
        config, log = read.config, read.log
        warnings = list(log.warnings)
        last = next((e.get("backend") for e in reversed(log.events)
                     if e["type"] in ("start", "resume") and e.get("backend")), None)
        if last is not None and last != backend:  # e.g. a robot's session resumed on null
            warnings.append(f"this session last ran on backend {last!r}, now on {backend!r}: "
                            f"pass --backend {last} to use that one")
        ctl = cls(folder, config, log, lock, warnings=warnings, force=force, backend=backend, render=render, render_root=render_root,
                  backend_options=backend_options, progress=progress)
        ctl.log_event("resume", backend=backend, rounds=ctl.round,
                      warnings=list(ctl.warnings), forced=bool(force), cached=ctl.cached_ops)
        ctl._log_query()
        ctl._save_cache()
        return ctl

    def _check_compatible(self) -> None:
        problems = compatibility_problems(self.config, self.dataset)
        if not problems:
            return
        message = f"session {self.id!r} does not match this install: " + "; ".join(problems)
        if not self._force:
            raise UserError(message + ". Pass --force (force=True) to resume anyway")
        self.warnings.append(message + " (forced)")

    def _new_learner(self) -> PreferenceLearner:
        return new_learner(self.config, self.dataset)

    # ---------------------------------------------------------------- state
    @property
    def round(self) -> int:
        """Rankings submitted so far (after undos)."""
        return sum(1 for op in self._ops if op.kind == "tell")

    @property
    def query(self) -> SessionQuery:
        return self._query

    @property
    def history(self) -> list[tuple[int, ...]]:
        """Submitted rankings (dataset ids, best first), oldest first, after undos."""
        return [op.ranking for op in self._ops if op.kind == "tell"]

    @property
    def favorite(self) -> int | None:
        return self._favorite

    @property
    def ended(self) -> bool:
        return self._ended

    def estimate(self) -> np.ndarray:
        """The learner's unit-norm estimate of the reward weights."""
        return np.asarray(self._learner.estimate(), dtype=float)

    def best_item(self) -> int:
        """Argmax of estimated reward over the dataset (not logged; see predicted_best)."""
        return int(np.argmax(self.dataset.features @ self.estimate()))

    def _make_query(self) -> SessionQuery:
        q = self._learner.ask()
        items = tuple(int(i) for i in q.items)
        return SessionQuery(
            round=self.round + 1,
            items=items,
            features=np.asarray(q.features),
            trajectories=self.dataset.trajectories[list(items)],
            index=len(self._ops),
        )

    def _provenance(self, items: Sequence[int]) -> dict[str, list[str]]:
        """``labels`` for an event: where each item came from (imported datasets only)."""
        if not self.dataset.sources:
            return {}
        return {"labels": [self.item_label(i) for i in items]}

    def _log_query(self) -> None:
        q = self._query
        self.log_event("query", round=q.round, index=q.index, items=list(q.items),
                       **self._provenance(q.items))

    def _check_open(self) -> None:
        if self._ended:
            raise UserError(f"session {self.id!r} has ended: resume it to continue")

    def _check_item(self, item: int) -> int:
        try:
            value = int(item)
        except (TypeError, ValueError):
            raise UserError(f"item {item!r} is not a dataset index") from None
        if value != item or not 0 <= value < len(self.dataset):
            raise UserError(f"item {item!r} is not in the dataset (0..{len(self.dataset) - 1})")
        return value

    # ---------------------------------------------------------------- operations
    def log_event(self, type: str, **data: Any) -> dict[str, Any]:
        """Append a generic event (the study logs ``questionnaire`` etc.)."""
        if self._ended and type != "end":
            raise UserError(f"session {self.id!r} has ended: resume it to continue")
        if type not in EVENT_TYPES:
            raise ValueError(f"unknown session event type {type!r}: one of "
                             f"{', '.join(sorted(EVENT_TYPES))}")
        event = self._log.append(type, **data)
        if type in STATE_EVENTS:
            try:
                record_log_holds(self.dir, self.config, event)
            except UserError as exc:  # the event is saved; only the watermark lags
                self.warnings.append(str(exc))
        return event

    def submit(self, ranking_best_first: Sequence[int]) -> SessionQuery:
        """Tell the ranking (dataset ids, best first) and show the next query."""
        self._check_open()
        q = self._query
        ranking = tuple(self._check_item(i) for i in ranking_best_first)
        if len(ranking) != len(q.items) or set(ranking) != set(q.items):
            raise UserError(f"a ranking must order exactly the shown items {list(q.items)} "
                            f"best first, each once; got {list(ranking)}")
        rows = [q.items.index(i) for i in ranking]
        snapshot = copy.deepcopy(self._learner)  # what an undo of this ranking restores
        self._learner.tell(rows)
        try:
            event = self.log_event("ranking", round=q.round, index=q.index,
                                   items=list(q.items), ranking=list(ranking), rows=rows,
                                   **self._provenance(ranking))
            checkpoint("session:ranking-logged")  # saved, not yet in memory
        except BaseException:  # not saved: neither is it learned
            self._learner = snapshot
            raise
        self._snapshots.append((len(self._ops), snapshot))
        self._ops.append(Op("tell", q.items, ranking, tuple(rows), seq=event["seq"]))
        self.cache.tells_since += 1
        query = self._next_query()
        self._save_cache()  # after the next query: the write never competes with it
        return query

    def skip(self) -> SessionQuery:
        """Discard the shown query without a ranking and draw another one."""
        self._check_open()
        q = self._query
        event = self.log_event("skip", round=q.round, index=q.index, items=list(q.items))
        self._learner.skip()
        self._ops.append(Op("skip", q.items, seq=event["seq"]))
        return self._next_query()

    def undo(self) -> SessionQuery:
        """Take back the last ranking: its query is shown again."""
        self._check_open()
        remaining = before_last_tell(self._ops)
        if remaining is None:
            raise UserError("nothing to undo: no ranking has been submitted")
        removed = self._ops[len(remaining)]
        self.log_event("undo", round=self.round, items=list(removed.items),
                       ranking=list(removed.ranking))
        with self.cache.lock:  # a snapshot being pickled (learner_cache) is not taken yet
            if self._snapshots and self._snapshots[-1][0] == len(remaining):
                self._learner = self._snapshots.pop()[1]
            else:  # more undos in a row than replay keeps snapshots for: replay again
                state = rebuild(remaining, self._new_learner, force=True)
                self._learner, self._snapshots = state.learner, state.snapshots
        self._ops = remaining
        return self._next_query()

    def _save_cache(self, background: bool = True) -> None:
        """Write the learner cache when :data:`CACHE_EVERY` rankings are not in it (in a
        thread), or, with ``background=False`` (closing), whenever it is behind."""
        if background and self.cache.tells_since < CACHE_EVERY:
            return
        self.cache.save(self._snapshots, self._ops, (self._log.seq, self._log.last_sum),
                        lambda: self._snapshots, background=background)

    def _next_query(self) -> SessionQuery:
        self.previews.cancel()
        self._query = self._make_query()
        try:
            self._log_query()
        except UserError as exc:  # the `query` event is informational (replay redraws it)
            self.warnings.append(str(exc))
        return self._query

    def set_favorite(self, item: int | None) -> None:
        """Keep ``item`` as the favorite for the whole session (``None`` clears it)."""
        self._check_open()
        value = None if item is None else self._check_item(item)
        self.log_event("favorite", item=value, round=self._query.round)
        self._favorite = value

    def predicted_best(self) -> int:
        """The dataset item with the highest estimated reward (argmax); logged."""
        self._check_open()
        item = self.best_item()
        score = float(self.dataset.features[item] @ self.estimate())
        self.log_event("predicted_best", item=item, round=self._query.round, score=score)
        return item

    # ---------------------------------------------------------------- previews
    @property
    def render_enabled(self) -> bool:
        return self.previews.enabled

    @render_enabled.setter
    def render_enabled(self, value: bool) -> None:
        self.previews.enabled = bool(value)

    def rate_hz(self, item: int) -> float:
        """The state rate ``item`` plays at: its own (imported recordings) or the domain's."""
        return self.dataset.rate_hz(item, float(self.domain.rate_hz))

    def duration_s(self, item: int) -> float:
        """How long ``item`` lasts when played (its real timing): its GIF lasts as long."""
        return len(self.dataset.trajectories[item]) / self.rate_hz(item)

    def item_label(self, item: int) -> str:
        """``#item`` and, for imported data, where it came from (file, recording, time)."""
        return self.dataset.item_label(item)

    def preview(self, item: int) -> Path | None:
        """The GIF of ``item`` if it is already rendered, else None (never renders)."""
        item = self._check_item(item)
        return self.previews.ready(self.dataset.trajectories[item], self.duration_s(item))

    def start_previews(
        self,
        on_ready: Callable[[int, Path], None] | None = None,
        on_error: Callable[[int, BaseException], None] | None = None,
        items: Sequence[int] | None = None,
    ) -> None:
        """Render the current query's GIFs (or ``items``) in a background thread.

        ``on_ready(item, path)`` is called from that thread for each GIF, if the query is
        still the current one; ``on_error(item, exc)`` when a render fails.
        """
        wanted = self._query.items if items is None else tuple(self._check_item(i) for i in items)
        self.previews.submit([(item, self.dataset.trajectories[item], self.duration_s(item))
                              for item in wanted], on_ready=on_ready, on_error=on_error)

    def wait_previews(self, timeout: float | None = None) -> bool:
        """Block until the queued previews are done (for scripts and tests); True if done."""
        return self.previews.wait(timeout)

    # ---------------------------------------------------------------- playback
    def play(self, item: int) -> PlayRequest:
        """Log a ``play`` of ``item`` and return what :meth:`run_play` needs (no I/O here)."""
        self._check_open()
        item = self._check_item(item)
        request = PlayRequest(item=item, trajectory=self.dataset.trajectories[item],
                              rate_hz=self.rate_hz(item), preview=self.preview(item))
        self.log_event("play", item=item, round=self._query.round, backend=self.backend_name,
                       rate_hz=round(request.rate_hz, 6), **self._provenance([item]))
        return request

    def play_favorite(self) -> PlayRequest:
        if self._favorite is None:
            raise UserError("no favorite yet: set one first")
        return self.play(self._favorite)

    @property
    def backend_name(self) -> str:
        return self._robot().name

    def backend(self) -> RobotBackend:
        """The robot backend (made when the session opened, connected on the first play)."""
        return self._robot().backend

    def _robot(self) -> Playback:
        if self.playback is None:
            raise UserError(f"session {self.id!r} is closed: resume it to play")
        return self.playback

    def run_play(self, request: PlayRequest, cancel: threading.Event | None = None) -> bool:
        """Blocking: open the GIF externally (rendering it if needed) and play on the backend.

        Front ends call this from a worker thread (or with a ``cancel`` a signal handler
        sets); ``cancel`` stops the robot early. True if it played to the end.
        """
        cancel = cancel or threading.Event()
        preview = request.preview
        if preview is None and self.previews.enabled:
            try:
                preview = self.previews.render(request.trajectory,
                                               len(request.trajectory) / request.rate_hz)
            except Exception as exc:  # no GIF; the robot still plays
                self.warnings.append(f"could not render item {request.item}: {exc}")
                preview = None
        if preview is not None and not cancel.is_set():
            from rankapp.render import open_externally

            open_externally(preview)
        if cancel.is_set():
            return False
        return self._robot().play(request.trajectory, request.rate_hz, cancel)

    def stop_robot(self) -> None:
        """Stop any motion now (thread-safe, idempotent)."""
        if self.playback is not None:
            self.playback.stop()

    # ---------------------------------------------------------------- ending
    def summary(self, reason: str | None = None) -> dict[str, Any]:
        """Rounds, ranking history, estimate, favorite and predicted best (not logged)."""
        skips = sum(1 for op in self._ops if op.kind == "skip")
        out: dict[str, Any] = {
            "id": self.id,
            "dir": str(self.dir),
            "domain": self.domain.name,
            "task": self.task,
            "sampler": self.config["sampler"],
            "participant": self.config.get("participant"),
            "rounds": self.round,
            "skips": skips,
            "history": [list(r) for r in self.history],
            "favorite": self._favorite,
            "predicted_best": self.best_item(),
            "estimate": [round(float(x), 6) for x in self.estimate()],
        }
        if reason is not None:
            out["reason"] = reason
        return out

    def end(self, reason: str = "user") -> dict[str, Any]:
        """Log ``end`` with the summary, stop previews and the robot, release the session."""
        if self._ended:
            return self.summary(reason)
        summary = self.summary(reason)
        try:
            self.log_event("end", **{k: v for k, v in summary.items() if k not in ("id", "dir")})
        except UserError as exc:  # e.g. disk full: every acknowledged event is already saved
            self.warnings.append(str(exc))
            summary["not_saved"] = str(exc)
        finally:
            self._ended = True
            self.close()
        return summary

    def close(self) -> None:
        """Release files, threads and the robot without logging (``end`` calls this)."""
        self._ended = True
        try:
            if self._log.is_open:  # before the lock is let go: only its holder writes here
                self._save_cache(background=False)
            self.cache.wait()
            self.previews.close()
            if self.playback is not None:
                playback, self.playback = self.playback, None
                playback.close()
        finally:
            self._log.close()
            self._lock.release()

    def __enter__(self) -> SessionController:
        return self

    def __exit__(self, *exc: object) -> None:
        if not self._ended:
            self.close()


__all__ = ["PlayRequest", "SessionController", "SessionQuery", "validate_session_id"]
