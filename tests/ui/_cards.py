"""Opening a page's view cards as a person does: the arrow ("show more") in the card's header.

The pages draw only their first view card at the start (``app.common.sections``); a test that reads another
view's data opens its card first. ``ALL`` opens every card of the page that is closed.
"""

from playwright.sync_api import Page, expect

#: Longest wait for a card's header to be drawn [ms] (the first page can take ~10 s here with other work).
HEADER_TIMEOUT_MS = 60_000
ALL = ""


def open_cards(page: Page, *titles: str) -> None:
    """Open the cards whose header holds each of ``titles`` (a substring); ``ALL``: every closed card."""
    headers = page.locator(".MuiCardHeader-root")
    if titles == (ALL,):
        # the page's own cards: the shell's About card is drawn first, the view cards with the page
        headers.filter(has_text="Presets").first.wait_for(timeout=HEADER_TIMEOUT_MS)
        closed = page.locator(".MuiCardHeader-root [aria-label='show more'][aria-expanded='false']")
        count = closed.count()
        assert count > 0, "no closed card to open (has pmui renamed the arrow's label?)"
        for _ in range(count):
            closed.first.click()
            page.wait_for_timeout(100)  # the click's round trip re-renders the card
        expect(closed).to_have_count(0, timeout=HEADER_TIMEOUT_MS)
        return
    for title in titles:
        button = headers.filter(has_text=title).get_by_role("button", name="show more")
        button.wait_for(timeout=HEADER_TIMEOUT_MS)
        if button.get_attribute("aria-expanded") == "false":
            button.click()
