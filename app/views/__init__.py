"""The app's views: :class:`panel.viewable.Viewer` subclasses that bind forms to cached results and plots."""
