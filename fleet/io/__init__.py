"""I/O at the edges: recording sinks, MCAP logs, plots, reading logs back.

The engine never imports this package; it hands snapshots to a sink
(:class:`fleet.engine.Sink`). Heavy libraries (mcap, matplotlib) are imported
only by the modules that need them.
"""

from fleet.io.read import read_mcap

__all__ = ["read_mcap"]
