"""liftoff explore: a local web page where the paper's map redraws as the sliders move.

An optional extra (``pip install 'liftoff[explore]'``, which brings Dash); ``import liftoff``
never imports it. Start it with ``liftoff explore`` or ``liftoff.explore.serve()``.

- ``compute``: controls to settings, the map, the selected case, the export (no Dash);
- ``figures``: the Plotly figures as dicts; ``app``: the Dash layout and callbacks;
- ``server``: the local server (a busy port is a clear error, Ctrl-C stops it).
"""

from .app import create_app
from .server import PortInUse, serve

__all__ = ["PortInUse", "create_app", "serve"]
