"""The start screen: a new session from the form, or resume one from the list."""

from __future__ import annotations

from textual.widgets import DataTable, Input, Select
from tui_support import SIZE, screen_after

from rankapp.tui.app import RankApp
from rankapp.tui.screens.ranking import RankingScreen
from rankapp.tui.screens.start import StartScreen

NO_RENDER = {"render": False}


async def test_new_session_from_the_form(sessions_dir):
    app = RankApp(sessions_dir, start_options=NO_RENDER)
    async with app.run_test(size=SIZE) as pilot:
        assert isinstance(app.screen, StartScreen)
        await pilot.click("#start-new")  # no participant yet: told so, stays
        assert isinstance(app.screen, StartScreen)
        assert any("participant" in n.message for n in app._notifications)
        await pilot.click("#participant")
        await pilot.press(*"P07")
        app.screen.query_one("#domain", Select).value = "jaco"
        await pilot.pause()
        assert app.screen.query_one("#task", Select).value == "marker"  # tasks follow domain
        app.screen.query_one("#sampler", Select).value = "cmaes"
        await pilot.click("#start-new")
        assert isinstance(await screen_after(pilot, app, RankingScreen), RankingScreen)
        config = app.controller.config
        assert (config["participant"], config["domain"], config["task"], config["sampler"]) == (
            "P07", "jaco", "marker", "cmaes")
        assert len(app.screen.cards[0].names) == 6  # JACO's six joints
        await pilot.press("q")
    assert app.controller.ended


async def test_a_seed_that_is_not_a_number_is_a_warning_not_a_crash(sessions_dir):
    app = RankApp(sessions_dir, start_options={**NO_RENDER, "participant": "P01"})
    async with app.run_test(size=SIZE) as pilot:
        for typed in ("-", "-3"):  # "-" passes the integer field; -3 is no seed
            seed = app.screen.query_one("#seed", Input)
            seed.value = ""
            seed.focus()
            await pilot.press(*typed, "enter")
            await pilot.pause()
            assert isinstance(app.screen, StartScreen)
        messages = [n.message for n in app._notifications]
        assert any("seed must be a whole number" in m.lower() for m in messages), messages
    assert not sessions_dir.exists() or not any(sessions_dir.iterdir())


async def test_a_sampler_flag_without_a_label_is_offered_too(sessions_dir):
    app = RankApp(sessions_dir, start_options={**NO_RENDER, "participant": "P03",
                                               "sampler": "random"})
    async with app.run_test(size=SIZE) as pilot:
        assert app.screen.query_one("#sampler", Select).value == "random"
        await pilot.click("#start-new")
        assert isinstance(await screen_after(pilot, app, RankingScreen), RankingScreen)
        assert app.controller.config["sampler"] == "random"
        await pilot.press("q")


async def test_a_backend_flag_with_options_is_kept_not_replaced_by_null(sessions_dir):
    spec = "sim:no_such_option=1"  # a spec with options, as for a real robot's port
    app = RankApp(sessions_dir, start_options={**NO_RENDER, "participant": "P04",
                                               "backend": spec})
    async with app.run_test(size=SIZE) as pilot:
        assert app.screen.query_one("#backend", Select).value == spec
        await pilot.click("#start-new")  # the spec reaches the backend, which refuses it
        await pilot.pause()
        assert isinstance(app.screen, StartScreen)
        assert any("no_such_option" in n.message for n in app._notifications)


async def test_flags_prefill_the_form(sessions_dir):
    options = {**NO_RENDER, "participant": "P02", "domain": "jaco", "task": "spoon",
               "sampler": "infogain", "seed": 7}
    app = RankApp(sessions_dir, start_options=options)
    async with app.run_test(size=SIZE):
        form = app.screen.options()
        assert {k: form[k] for k in ("participant", "domain", "task", "sampler", "seed")} == {
            "participant": "P02", "domain": "jaco", "task": "spoon", "sampler": "infogain",
            "seed": 7}


async def test_resume_from_the_list(make_controller, sessions_dir):
    old = make_controller(participant="P03")
    old.set_favorite(old.query.items[0])
    old.submit(old.query.items)
    second_query = old.query.items
    old.close()  # the operator closed the app without ending
    app = RankApp(sessions_dir, start_options=NO_RENDER)
    async with app.run_test(size=SIZE) as pilot:
        table = app.screen.query_one(DataTable)
        assert table.row_count == 1
        assert str(table.get_row_at(0)[0]) == old.id
        await pilot.click("#resume")
        assert isinstance(await screen_after(pilot, app, RankingScreen), RankingScreen)
        ctl = app.controller
        assert ctl.id == old.id and ctl.round == 1 and ctl.favorite == old.favorite
        assert app.screen.order == list(second_query)
        await pilot.press("u")  # the resumed session still undoes its first ranking
        assert ctl.round == 0
        await pilot.press("q")


async def test_resume_refused_without_force_then_forced(make_controller, sessions_dir):
    import json

    old = make_controller(participant="P04")
    old.submit(old.query.items)
    old.close()
    config = old.dir / "session.json"
    data = json.loads(config.read_text())
    data["rankapp_version"] = "0.0.0-other"  # as if written by another install
    config.write_text(json.dumps(data))
    app = RankApp(sessions_dir, start_options=NO_RENDER)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.click("#resume")
        assert isinstance(app.screen, StartScreen)  # refused, told why, no crash
        assert any("--force" in n.message for n in app._notifications)
        await pilot.click("#force")
        await pilot.click("#resume")
        assert isinstance(await screen_after(pilot, app, RankingScreen), RankingScreen)
        assert app.controller.round == 1
        for _ in range(50):  # the screen notifies from on_mount, which may not have run yet
            if any("forced" in n.message for n in app._notifications):
                break
            await pilot.pause(0.02)
        assert any("forced" in n.message for n in app._notifications)  # the warning shows
        await pilot.press("q")
