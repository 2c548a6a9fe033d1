"""``--learner-option KEY=VALUE``: parsed against LearnerConfig, used, recorded, reproduced."""

from __future__ import annotations

import json
import shlex
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rankapp.cli import main
from rankapp.learning import LearnerConfig
from rankapp.learning.presets import parse_options
from rankapp.session.controller import RECORDED_SINCE, SessionController
from rankapp.session.options import SessionOptions, open_session

#: what a new session records of RECORDED_SINCE: the defaults of this release
RECORDED_NOW = {"move_kernel": "imh", "temper_step": 1.5, "temper_evidence": 0.75,
                "center_pull": None, "ig_pool": 45, "spread_max": 3.0,
                "ig_consistency": 1.0, "spread_power": 1.5}
#: numeric options whose range LearnerConfig checks (tested on their own below): values it
#: takes, values it refuses
RANGED = {"center_pull": ((0.0, 1.0), (-0.5, 1.5)), "temper_step": ((1.5, 10.0), (0.5, -0.5)),
          "ig_consistency": ((0.0, 3.0), (-0.5, -2.0))}
NUMERIC = [f for f in fields(LearnerConfig)
           if str(f.type).split(" ")[0] in ("int", "float") and f.name not in RANGED]


@settings(max_examples=60, deadline=None)
@given(field=st.sampled_from(NUMERIC), value=st.integers(-10**6, 10**6))
def test_a_numeric_option_is_its_fields_type(field, value: int) -> None:
    kind = str(field.type)
    parsed = parse_options([f"{field.name}={value}"])[field.name]
    assert type(parsed) is (int if kind.startswith("int") else float)
    assert parsed == value


@pytest.mark.parametrize("name", sorted(RANGED))
def test_a_ranged_option_takes_its_range_and_refuses_what_is_outside(name: str) -> None:
    taken, refused = RANGED[name]
    for value in taken:
        assert parse_options([f"{name}={value}"]) == {name: value}
    for value in refused:
        with pytest.raises(ValueError, match=f"{name} must be"):
            parse_options([f"{name}={value}"])


@settings(max_examples=60, deadline=None)
@given(text=st.text(min_size=1, max_size=20))
def test_a_bad_option_is_a_one_line_value_error(text: str) -> None:
    for spec in (text, f"no_such_option={text}", f"reveal_memory={text}x"):
        try:
            parse_options([spec])
        except ValueError as exc:
            assert "\n" not in str(exc)


def test_optional_fields_take_none_and_choices_are_checked() -> None:
    assert parse_options(["ig_pool=none", "reveal_form=log"]) == {"ig_pool": None,
                                                                  "reveal_form": "log"}
    with pytest.raises(ValueError, match="reveal_form must be one of"):
        parse_options(["reveal_form=square"])


def _table1(out: Path, *options: str) -> dict:
    args = ["simulate", "table1", "--users", "2", "--rounds", "4", "--dims", "6",
            "--samplers", "informative-revealing", "--workers", "1", "--out", str(out)]
    for opt in options:
        args += ["--learner-option", opt]
    assert main(args) == 0
    return json.loads((out / "results.json").read_text())


def _per_user(record: dict) -> list[float]:
    return record["cells"][0]["auc"]["quality"]["per_user"]


def test_simulate_uses_records_and_reproduces_the_options(tmp_path: Path) -> None:
    plain = _table1(tmp_path / "plain")
    log = _table1(tmp_path / "log", "reveal_form=log", "reveal_weight=3")
    assert plain["config"]["options"] is None
    assert log["config"]["options"] == {"reveal_form": "log", "reveal_weight": 3.0}
    assert "--learner-option reveal_form=log --learner-option reveal_weight=3" in log["command"]
    assert _per_user(log) != _per_user(plain)  # the option reached the learner
    again = shlex.split(log["command"])[1:] + ["--out", str(tmp_path / "again")]
    assert main(again) == 0
    redo = json.loads((tmp_path / "again" / "results.json").read_text())
    assert _per_user(redo) == _per_user(log)


def test_simulate_refuses_a_bad_option_in_one_line(tmp_path: Path, capsys) -> None:
    assert main(["simulate", "table1", "--users", "1", "--learner-option", "reveal_memory=x",
                 "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("rankapp: error: --learner-option") and "\n" not in err


def test_a_session_records_its_options_and_resumes_with_them(tmp_path: Path) -> None:
    base = SessionOptions(sessions_dir=tmp_path, sampler="informative-revealing",
                          session_id="s1", render=False,
                          learner_options={"reveal_form": "log", "reveal_weight": 2.0})
    ctl = open_session(base)
    first = list(ctl.query.items)
    ctl.submit(first)
    second = list(ctl.query.items)
    ctl.close()
    config = json.loads((tmp_path / "s1" / "session.json").read_text())
    assert config["learner"]["options"] == {**RECORDED_NOW, "reveal_form": "log",
                                           "reveal_weight": 2.0}
    ctl = open_session(SessionOptions(sessions_dir=tmp_path, resume="s1", render=False))
    try:
        assert list(ctl.query.items) == second  # replayed with the same learner
    finally:
        ctl.close()


def test_headless_refuses_options_on_resume(tmp_path: Path, capsys) -> None:
    assert main(["run", "--headless", "--resume", "s1", "--sessions-dir", str(tmp_path),
                 "--learner-option", "reveal_form=log"]) == 2
    assert "a resumed one keeps the options" in capsys.readouterr().err


def test_a_session_written_before_its_moves_were_recorded_replays_with_the_random_walk(
        tmp_path: Path) -> None:
    """A 0.3.0 session's ``session.json`` holds no move kernel (nor any options when none were
    given): it ran the random-walk moves, so it is resumed with them and replays exactly,
    where the current default (independence moves) would ask other queries."""
    ctl = open_session(SessionOptions(sessions_dir=tmp_path, sampler="cmaes-ig", seed=3,
                                      session_id="old", render=False,
                                      learner_options=dict(RECORDED_SINCE)))
    for _ in range(4):
        ctl.submit(list(ctl.query.items))
    fifth = list(ctl.query.items)
    ctl.close()
    path = tmp_path / "old" / "session.json"
    config = json.loads(path.read_text())
    assert config["learner"].pop("options") == RECORDED_SINCE
    path.write_text(json.dumps(config, indent=2))  # as 0.3.0 wrote it
    ctl = open_session(SessionOptions(sessions_dir=tmp_path, resume="old", render=False))
    try:
        assert ctl._learner.belief.move_kernel == "rwm"
        assert list(ctl.query.items) == fifth
    finally:
        ctl.close()
    # a new session records the default it ran with, and asks other queries from the
    # second on (its belief moves differently once the first ranking resamples it)
    new = open_session(SessionOptions(sessions_dir=tmp_path, sampler="cmaes-ig", seed=3,
                                      session_id="new", render=False))
    try:
        assert new.config["learner"]["options"] == RECORDED_NOW
        assert new._learner.belief.move_kernel == "imh"
    finally:
        new.close()


def _queries(ctl: SessionController, rounds: int) -> list[list[int]]:
    """The items of ``rounds`` queries, each ranked at random (a coin-flipping user, whom
    cmaes-ig tempers within a dozen rankings), and of the next one."""
    rng = np.random.default_rng(0)
    shown = []
    for _ in range(rounds):
        shown.append(list(ctl.query.items))
        ctl.submit([shown[-1][i] for i in rng.permutation(len(shown[-1]))])
    return [*shown, list(ctl.query.items)]


def _written_by_an_older_release(tmp_path: Path, ran: dict[str, float | int | None],
                                 recorded: dict[str, str | float], rounds: int
                                 ) -> tuple[list[list[int]], SessionController]:
    """A cmaes-ig session run with the learner options ``ran``, its session.json rewritten
    to record only ``recorded`` (as the older release wrote it), then resumed: the queries
    it asked and the resumed controller (close it)."""
    ctl = open_session(SessionOptions(sessions_dir=tmp_path, sampler="cmaes-ig", seed=3,
                                      session_id="old", render=False, learner_options=ran))
    asked = _queries(ctl, rounds)
    ctl.close()
    path = tmp_path / "old" / "session.json"
    config = json.loads(path.read_text())
    config["learner"]["options"] = recorded
    path.write_text(json.dumps(config, indent=2))
    return asked, open_session(SessionOptions(sessions_dir=tmp_path, resume="old",
                                              render=False))


def _new_session_asks_otherwise(tmp_path: Path, asked: list[list[int]]) -> None:
    new = open_session(SessionOptions(sessions_dir=tmp_path, sampler="cmaes-ig", seed=3,
                                      session_id="new", render=False))
    try:
        assert _queries(new, len(asked) - 1) != asked
    finally:
        new.close()


def test_a_session_written_before_its_tempering_was_recorded_replays_with_the_old_rule(
        tmp_path: Path) -> None:
    """A session of the independence moves' first release records only its move kernel: it
    tempered its belief at once, on the evidence 0.7, so it is resumed so and replays
    exactly; the current rule (steps of 1.5x, evidence 0.75) asks other queries once it
    tempers."""
    pool = {"center_pull": 0.0, "ig_pool": 30, "spread_max": 5.0,  # (that release's pool)
            "ig_consistency": 0.0, "spread_power": 2.0}
    asked, ctl = _written_by_an_older_release(
        tmp_path, {"temper_step": None, "temper_evidence": 0.7, **pool},
        {"move_kernel": "imh"}, rounds=16)
    try:
        cfg = ctl._learner.config
        assert (cfg.temper_step, cfg.temper_evidence) == (None, 0.7)
        assert list(ctl.query.items) == asked[-1]
        assert ctl._learner.belief.beta < 10.0  # it did temper: the pin is what replays it
    finally:
        ctl.close()
    _new_session_asks_otherwise(tmp_path, asked)


def test_a_session_written_before_its_pool_centre_was_recorded_replays_with_the_old_pool(
        tmp_path: Path) -> None:
    """A session of the ninth round records its moves and its tempering, not its pool: that
    was drawn at CMA-ES's mean, IG chose among 30 and widened up to 5x, so it is resumed so
    and replays exactly; the current pool (centred on the belief's estimate) asks other
    queries."""
    asked, ctl = _written_by_an_older_release(
        tmp_path, {"center_pull": 0.0, "ig_pool": 30, "spread_max": 5.0,
                   "ig_consistency": 0.0, "spread_power": 2.0},
        {"move_kernel": "imh", "temper_step": 1.5, "temper_evidence": 0.75}, rounds=8)
    try:
        cfg = ctl._learner.config
        assert (cfg.center_pull, cfg.ig_pool, cfg.spread_max) == (0.0, 30, 5.0)
        assert list(ctl.query.items) == asked[-1]
    finally:
        ctl.close()
    _new_session_asks_otherwise(tmp_path, asked)


def test_a_session_written_before_ig_followed_the_user_was_recorded_replays_with_the_old_ig(
        tmp_path: Path) -> None:
    """A session of the tenth round records its pool, not how IG reads the user: it scored
    IG at the belief's own rationality and widened by the power 2, so it is resumed so and
    replays exactly; the current rule (IG at the user's consistency, power 1.5) asks other
    queries once the user reads inconsistent."""
    tenth = {"move_kernel": "imh", "temper_step": 1.5, "temper_evidence": 0.75,
             "center_pull": None, "ig_pool": 45, "spread_max": 3.0}
    asked, ctl = _written_by_an_older_release(
        tmp_path, {"ig_consistency": 0.0, "spread_power": 2.0}, tenth, rounds=8)
    try:
        cfg = ctl._learner.config
        assert (cfg.ig_consistency, cfg.spread_power) == (0.0, 2.0)
        assert list(ctl.query.items) == asked[-1]
    finally:
        ctl.close()
    _new_session_asks_otherwise(tmp_path, asked)
