"""A Bokeh document that looks like a server session's, for the tests of what the pages do in one.

``session_document()`` is what ``app.limits.session_alive``, ``app.updates.set_busy`` and Panel look at: a
document with a session context that is not destroyed. ``connected(doc)`` makes it Panel's current document,
marked as a session whose browser has connected (``app.updates.batched`` and ``in_next_message`` act only on
those).
"""

import contextlib
from collections.abc import Iterator

import panel as pn
from bokeh.document import Document
from panel.io.state import set_curdoc


class SessionContext:
    """A server session's context, not destroyed."""

    destroyed = False


def session_document(context: SessionContext | None = None) -> Document:
    """A document whose session context is ``context`` (a new one if None)."""
    doc = Document()
    context = SessionContext() if context is None else context
    doc._session_context = lambda: context  # type: ignore[assignment]  (Bokeh stores a weakref-like callable)
    return doc


@contextlib.contextmanager
def connected(doc: Document) -> Iterator[None]:
    """``doc`` as Panel's current document, marked as a session whose browser is connected."""
    with set_curdoc(doc):
        pn.state._connected[doc] = True
        try:
            yield
        finally:
            del pn.state._connected[doc]
