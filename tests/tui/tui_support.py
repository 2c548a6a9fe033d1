"""Constants and helpers shared by the TUI tests (importable by name: pytest puts this
folder on sys.path)."""

from __future__ import annotations

from textual.app import App
from textual.pilot import Pilot
from textual.screen import Screen

SIZE = (120, 40)  # terminal size every TUI test and snapshot runs at


async def screen_after(pilot: Pilot, app: App, kind: type[Screen], pauses: int = 50) -> Screen:
    """The app's screen once it is a ``kind``, after at most ``pauses`` idle waits (a
    dismissed screen's callback pushes the next one a message later, which one pause does
    not always cover on a loaded machine); the screen it stayed on if never."""
    for _ in range(pauses):
        if isinstance(app.screen, kind):
            break
        await pilot.pause(0.01)
    return app.screen
