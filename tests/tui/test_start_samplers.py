"""Every registered sampler is on the start screen's list; a revealing one starts a session."""

from __future__ import annotations

import pytest
from textual.widgets import Select
from tui_support import SIZE, screen_after

from rankapp.session.samplers import REGISTRY
from rankapp.tui.app import RankApp
from rankapp.tui.screens.ranking import RankingScreen


@pytest.mark.parametrize("sampler", ["revealing", "informative-revealing"])
async def test_a_revealing_sampler_chosen_on_the_form_runs_the_session(sessions_dir, sampler):
    app = RankApp(sessions_dir, start_options={"render": False, "participant": "P05"})
    async with app.run_test(size=SIZE) as pilot:
        select = app.screen.query_one("#sampler", Select)
        offered = [value for _, value in app.screen._sampler_options()]
        assert offered == list(REGISTRY)
        select.value = sampler  # a value not among the options would raise
        await pilot.pause()
        await pilot.click("#start-new")
        assert isinstance(await screen_after(pilot, app, RankingScreen), RankingScreen)
        await pilot.pause()  # let the ranking screen finish mounting before it is quit
        assert app.controller.config["sampler"] == sampler
        assert len(set(app.screen.order)) == app.controller.config["query_size"]
        await pilot.press("q")
    assert app.controller.ended


async def test_learner_options_given_on_the_command_line_reach_the_session(sessions_dir):
    """`rankapp tui --learner-option reveal_form=log` without --domain: the start screen's
    session gets the option (recorded in session.json)."""
    app = RankApp(sessions_dir, start_options={"render": False, "participant": "P06",
                                               "learner_options": {"reveal_form": "log"}})
    async with app.run_test(size=SIZE) as pilot:
        app.screen.query_one("#sampler", Select).value = "informative-revealing"
        await pilot.pause()
        await pilot.click("#start-new")
        assert isinstance(await screen_after(pilot, app, RankingScreen), RankingScreen)
        await pilot.pause()  # let the ranking screen finish mounting before it is quit
        assert app.controller.config["learner"]["options"] == {
            "move_kernel": "imh", "temper_step": 1.5, "temper_evidence": 0.75,
            "center_pull": None, "ig_pool": 45, "spread_max": 3.0, "ig_consistency": 1.0,
            "spread_power": 1.5, "reveal_form": "log"}
        await pilot.press("q")
