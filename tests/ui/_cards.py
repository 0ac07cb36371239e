"""Opening a page's view cards as a person does: the arrow ("show more") in the card's header.

The pages draw only their first view card at the start (``app.common.sections``); a test that reads another
view's data opens its card first. ``ALL`` opens every card of the page that is closed. A view is updated only
while its card is on the screen: :func:`show_card` scrolls to it.
``benchmarks/bench_app_latency.py`` opens the cards with :func:`open_every_card` too.
"""

import contextlib
import time

from playwright.sync_api import Page, expect

#: Longest wait for a card's header to be drawn, or for all the closed cards to open [ms] (the first page can
#: take ~10 s here with other work).
HEADER_TIMEOUT_MS = 60_000
#: Longest wait for one click's card to show as open [ms]. The arrow's ``aria-expanded`` is the card's state in
#: the browser (pmui's ``useState``), set in the click's own event handler, and Playwright's click and the
#: count are both evaluated in the page, after any long task in it; so a card that is not open by then was
#: not clicked (the click was lost) and is clicked again.
CLICK_TIMEOUT_MS = 10_000
#: The arrow of a closed card.
CLOSED = ".MuiCardHeader-root [aria-label='show more'][aria-expanded='false']"
ALL = ""
#: The page is drawn: every view of Bokeh's document reports it has finished. The card headers come one group
#: after another (here the de Laval page showed 1, 2, 3, 6, then 7 headers over 0.5 s, idle 0.4 s after the
#: last); counted before that, the closed cards still to come are missed (CI once left three of them closed).
IDLE = "() => window.Bokeh && Bokeh.documents.length > 0 && Bokeh.documents[0].is_idle"


def open_every_card(page: Page) -> int:
    """Open every closed card of the page; returns how many were closed.

    The closed cards are counted once the page is drawn (:data:`IDLE`), and clicked from the bottom up: an
    opening card grows downwards, so it moves none of the headers still to be clicked (clicked top-down, a click
    aimed while the card above was still growing could land on another card's arrow and close it). Each click
    is followed by a wait until one card fewer is closed; a lost click is repeated, and a card closed by mistake
    is opened again, until none is closed or :data:`HEADER_TIMEOUT_MS` has passed.
    """
    page.wait_for_function(IDLE, timeout=HEADER_TIMEOUT_MS)
    closed = page.locator(CLOSED)
    count = closed.count()
    assert count > 0, "no closed card to open (has pmui renamed the arrow's label?)"
    deadline = time.monotonic() + HEADER_TIMEOUT_MS / 1e3
    remaining = count
    while remaining and time.monotonic() < deadline:
        closed.last.click()
        with contextlib.suppress(AssertionError):  # lost, or a card closed by mistake: count again, click again
            expect(closed).to_have_count(remaining - 1, timeout=CLICK_TIMEOUT_MS)
        remaining = closed.count()
    expect(closed).to_have_count(0, timeout=1)
    return count


def open_cards(page: Page, *titles: str) -> None:
    """Open the cards whose header holds each of ``titles`` (a substring); ``ALL``: every closed card."""
    headers = page.locator(".MuiCardHeader-root")
    if titles == (ALL,):
        # the page's own sidebar (the shell's About card is drawn first), then its cards (open_every_card)
        headers.filter(has_text="Presets").first.wait_for(timeout=HEADER_TIMEOUT_MS)
        open_every_card(page)
        return
    for title in titles:
        button = headers.filter(has_text=title).get_by_role("button", name="show more")
        button.wait_for(timeout=HEADER_TIMEOUT_MS)
        if button.get_attribute("aria-expanded") == "false":
            button.click()
            expect(button).to_have_attribute("aria-expanded", "true", timeout=CLICK_TIMEOUT_MS)


def show_card(page: Page, title: str) -> None:
    """Scroll the card whose header holds ``title`` to the top of the page's view, as a person does to look at it.

    A view is updated only while its card is on the screen (``app.common.sections``): a test that reads the data
    of a view after a change shows its card first, and the view catches up then.
    """
    header = page.locator(".MuiCardHeader-root").filter(has_text=title).first
    header.wait_for(timeout=HEADER_TIMEOUT_MS)
    header.evaluate("el => el.scrollIntoView({block: 'start'})")
