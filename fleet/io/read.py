"""Read a run's MCAP log back into pandas frames."""

from __future__ import annotations

import json
from pathlib import Path


def read_mcap(path: str | Path) -> dict:
    """Frames from a ``run.mcap`` written by ``fleet run --mcap``.

    Returns ``{"trajectories", "events", "log", "tf"}``: the first two hold the
    columns of :class:`fleet.io.record.Recorder`'s frames, ``log`` the
    ``foxglove.Log`` lines (``time_s``, ``level``, ``message``) and ``tf`` the
    frame transforms (``time_s``, ``frame``, ``x_m``, ``y_m``, ``z_m``).
    """
    import pandas as pd
    from mcap.reader import make_reader

    state, events, log, tf = [], [], [], []
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, _, message in reader.iter_messages(log_time_order=True):
            data = json.loads(message.data)
            name = schema.name if schema is not None else ""
            if name == "fleet.VehicleStates":
                for v in data["vehicles"]:
                    state.append({"trial": data["trial"], "time_s": data["time_s"], **v})
            elif name == "fleet.Events":
                events.extend(data["events"])
            elif name == "foxglove.Log":
                log.append({"time_s": message.log_time / 1e9, "level": data["level"], "message": data["message"]})
            elif name == "foxglove.FrameTransforms":
                for t in data["transforms"]:
                    tr = t["translation"]
                    tf.append({"time_s": message.log_time / 1e9, "frame": t["child_frame_id"],
                               "x_m": tr["x"], "y_m": tr["y"], "z_m": tr["z"]})  # fmt: skip
    traj = pd.DataFrame(state)
    if len(traj):
        traj = traj.astype({c: float for c in traj.columns if c.endswith(("_m", "_s", "_mps"))})
        traj = traj.sort_values(["trial", "vehicle", "time_s"], kind="stable", ignore_index=True)
    return {
        "trajectories": traj,
        "events": pd.DataFrame(events),
        "log": pd.DataFrame(log),
        "tf": pd.DataFrame(tf),
    }
