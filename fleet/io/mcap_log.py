"""Write a recorded run as an MCAP file that Foxglove opens without extensions.

Channels (JSON encoding; log times are simulation times in nanoseconds):

* ``/tf`` (``foxglove.FrameTransforms``): at each time, the pose of every
  logged vehicle, frame ``t<trial>/v<vehicle>``, and of the ship, frame
  ``ship``, in the local metric frame ``world`` (x east, y north, z up, metres
  from the target area; the sea surface is z = 0).
* ``/scene`` (``foxglove.SceneUpdate``): the seafloor as a triangle list, the
  targets, a body per vehicle (frame-locked cylinder), the ship, and landed
  landers as they land.
* ``/acoustics`` (``foxglove.SceneUpdate``): every fix as a short-lived line
  from the ship to the vehicle (one update per time holds that time's fixes).
* ``/log`` (``foxglove.Log``): one line per fix and per landing.
* ``/events`` (``fleet.Events``): fixes and landings as records, per time.
* ``/t<trial>/state`` (``fleet.VehicleStates``): numeric channels for plots, one
  message per time with a ``vehicles`` list (plot e.g.
  ``/t0/state.vehicles[3].fix_age_s``): fix age, estimated and true offset
  from the target, depth, dive rate, commanded lateral speed.

Messages are bundled per time (all vehicles' transforms, states and fixes in
one message each), which keeps a 16-glider, 4000 s trial near 60,000
messages.

The ``foxglove.*`` schemas are Foxglove's published JSON Schemas, shipped in
``fleet/io/schemas`` (see the README there).
"""

from __future__ import annotations

import json
from importlib.resources import files
from pathlib import Path

import numpy as np

from fleet.scenario import Scenario

IDENTITY = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
FOXGLOVE = ("FrameTransforms", "SceneUpdate", "Log")
#: Seafloor triangle grid: at most this many cells per side (2 triangles each).
FLOOR_CELLS = 48
#: Lifetime of the ship-to-vehicle line drawn for a fix (s).
PING_LINE_S = 1.0

STATE_FIELDS = ("x_m", "y_m", "depth_m", "offset_x_m", "offset_y_m", "est_offset_x_m",
                "est_offset_y_m", "fix_age_s", "dive_rate_mps", "cmd_vx_mps", "cmd_vy_mps")  # fmt: skip


def _bundle_schema(title: str, description: str, head: dict, key: str, items: dict, required: list) -> dict:
    """JSON Schema of a message holding ``head`` fields and a list ``key`` of records."""
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": {
            **head,
            key: {"type": "array", "items": {"type": "object", "properties": items, "required": required}},
        },
        "required": [*head, key],
    }


_NUM, _INT, _STR = {"type": "number"}, {"type": "integer"}, {"type": "string"}
VEHICLE_STATES_SCHEMA = _bundle_schema(
    "fleet.VehicleStates",
    "The falling vehicles of one trial at one time (SI units; offsets from targets).",
    {"time_s": _NUM, "trial": _INT},
    "vehicles",
    {"vehicle": _INT, "group": _STR, **{k: {"type": ["number", "null"]} for k in STATE_FIELDS}},
    ["vehicle"],
)
EVENTS_SCHEMA = _bundle_schema(
    "fleet.Events",
    "Discrete events at one time: fixes delivered, landings, replies lost or collided.",
    {"time_s": _NUM},
    "events",
    {"time_s": _NUM, "trial": _INT, "vehicle": _INT, "kind": _STR, "slant_range_m": _NUM,
     "x_m": _NUM, "y_m": _NUM, "depth_m": _NUM},  # fmt: skip
    ["time_s", "trial", "vehicle", "kind"],
)


def foxglove_schema(name: str) -> dict:
    """Foxglove's published JSON Schema for ``foxglove.<name>``."""
    return json.loads((files("fleet.io") / "schemas" / f"foxglove.{name}.json").read_text())


def _stamp(t_s: float) -> dict:
    ns = int(round(t_s * 1e9))
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _color(r, g, b, a=1.0) -> dict:
    return {"r": r, "g": g, "b": b, "a": a}


def _pose(x=0.0, y=0.0, z=0.0) -> dict:
    return {"position": {"x": float(x), "y": float(y), "z": float(z)}, "orientation": IDENTITY}


def _entity(t_s: float, frame: str, ident: str, lifetime_s: float = 0.0, locked=False, **prims) -> dict:
    """A SceneEntity; every primitive list is required by the schema, so all are sent."""
    life = _stamp(lifetime_s)
    e = {
        "timestamp": _stamp(t_s), "frame_id": frame, "id": ident, "lifetime": life,
        "frame_locked": locked, "metadata": [],
    }  # fmt: skip
    for kind in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"):
        e[kind] = prims.get(kind, [])
    return e


def _line(points, color) -> dict:
    return {
        "type": 0, "pose": _pose(), "thickness": 2.0, "scale_invariant": True,
        "points": [{"x": float(x), "y": float(y), "z": float(z)} for x, y, z in points],
        "color": color, "colors": [], "indices": [],
    }  # fmt: skip


def _cylinder(x, y, z, diameter, length, color) -> dict:
    return {
        "pose": _pose(x, y, z), "size": {"x": diameter, "y": diameter, "z": length},
        "bottom_scale": 1.0, "top_scale": 1.0, "color": color,
    }  # fmt: skip


def _floor(scenario: Scenario, half_m: float) -> dict:
    """The seafloor as a triangle list: the bathymetry's mesh decimated to FLOOR_CELLS a side."""
    from fleet.ocean.seafloor import Heightfield, build_heightfield

    depth = scenario.ocean.depth_m
    field = build_heightfield(scenario.ocean.seafloor, depth)
    if field is None:  # flat: a plain square around the deployment
        g = np.linspace(-half_m, half_m, FLOOR_CELLS + 1)
        field = Heightfield(-half_m, -half_m, float(g[1] - g[0]), np.full((g.size, g.size), depth))
    mesh = field.to_mesh(max_cells=FLOOR_CELLS)
    pts = [{"x": float(x), "y": float(y), "z": float(z)} for x, y, z in mesh.vertices[mesh.faces.ravel()]]
    return {"pose": _pose(), "points": pts, "color": _color(0.55, 0.45, 0.3, 0.9), "colors": [], "indices": []}


def write_mcap(path: str | Path, scenario: Scenario, trajectories, events) -> dict:
    """Write ``trajectories`` and ``events`` (from :class:`fleet.io.record.Recorder`).

    Returns counts of messages per topic.
    """
    from mcap.writer import CompressionType, Writer

    from fleet import __version__

    msgs: list[tuple[int, int, str, dict]] = []  # (log_time_ns, order, topic, payload)

    def add(t_s: float, topic: str, payload: dict) -> None:
        msgs.append((int(round(t_s * 1e9)), len(msgs), topic, payload))

    from fleet.deployment import build_plan, ship_position

    plan = build_plan(scenario)
    depth = scenario.ocean.depth_m
    extent = float(np.nanmax(np.abs(trajectories[["x_m", "y_m"]].to_numpy()))) if len(trajectories) else 0.0
    half = max(50.0, 1.2 * extent, 1.2 * float(np.max(np.abs(plan.target_m))))
    keys = trajectories[["trial", "vehicle"]].drop_duplicates().to_numpy()
    frame = {(int(t), int(v)): f"t{int(t)}/v{int(v)}" for t, v in keys}

    # t = 0: the static scene, the ship's frame
    add(0.0, "/tf", {"transforms": [{"timestamp": _stamp(0.0), "parent_frame_id": "world", "child_frame_id": "ship",
                     "translation": {"x": 0.0, "y": 0.0, "z": 0.0}, "rotation": IDENTITY}]})  # fmt: skip
    scene = [
        _entity(0.0, "world", "seafloor", triangles=[_floor(scenario, half)]),
        _entity(0.0, "world", "targets", cylinders=[
            _cylinder(tx, ty, -depth + 0.5, 2 * scenario.scoring.tolerance_m, 1.0, _color(0.1, 0.8, 0.2, 0.5))
            for tx, ty in np.unique(plan.target_m, axis=0)]),
        _entity(0.0, "ship", "ship", cubes=[{"pose": _pose(0, 0, 2.0), "size": {"x": 60.0, "y": 12.0, "z": 4.0}, "color": _color(0.8, 0.8, 0.85)}]),
    ]  # fmt: skip
    for fr in frame.values():
        scene.append(_entity(0.0, fr, f"body-{fr}", locked=True,
                             cylinders=[_cylinder(0, 0, 0, 0.127, 0.7772, _color(1.0, 0.6, 0.0))]))  # fmt: skip
    add(0.0, "/scene", {"deletions": [], "entities": scene})

    traj = trajectories.sort_values(["time_s", "trial", "vehicle"], kind="stable")
    cols = {c: traj[c].tolist() for c in ("time_s", "trial", "vehicle", "group", *STATE_FIELDS)}
    times = traj["time_s"].to_numpy()
    starts = np.flatnonzero(np.r_[True, times[1:] != times[:-1]]).tolist() + [len(times)]
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        t_s = cols["time_s"][a]
        tfs, by_trial = [], {}
        for r in range(a, b):
            trial, veh = cols["trial"][r], cols["vehicle"][r]
            tfs.append({"timestamp": _stamp(t_s), "parent_frame_id": "world",
                        "child_frame_id": frame[(trial, veh)],
                        "translation": {"x": cols["x_m"][r], "y": cols["y_m"][r], "z": -cols["depth_m"][r]},
                        "rotation": IDENTITY})  # fmt: skip
            state = {"vehicle": veh, "group": cols["group"][r]}
            for k in STATE_FIELDS:
                val = cols[k][r]
                state[k] = None if val != val else val  # JSON has no NaN
            by_trial.setdefault(trial, []).append(state)
        sx, sy = ship_position(plan.track_m, plan.track_s, t_s)  # the planned track
        tfs.append({"timestamp": _stamp(t_s), "parent_frame_id": "world", "child_frame_id": "ship",
                    "translation": {"x": float(sx), "y": float(sy), "z": 0.0}, "rotation": IDENTITY})  # fmt: skip
        add(t_s, "/tf", {"transforms": tfs})
        for trial, vehicles in by_trial.items():
            add(t_s, f"/t{trial}/state", {"time_s": t_s, "trial": trial, "vehicles": vehicles})
    ev_rows = events.sort_values(["time_s", "trial", "vehicle"], kind="stable").to_dict("records")
    for k, e in enumerate(ev_rows):
        t_s = e["time_s"]
        if k == 0 or t_s != ev_rows[k - 1]["time_s"]:
            pings, bundle = [], []
        fr = frame[(e["trial"], e["vehicle"])]
        bundle.append(e)
        if e["kind"] == "fix":
            text = f"fix {fr}: slant range {e['slant_range_m']:.1f} m"
            pings.append(_entity(t_s, "world", f"ping-{fr}", PING_LINE_S, lines=[
                _line([(*ship_position(plan.track_m, plan.track_s, t_s), 0.0),
                       (e["x_m"], e["y_m"], -e["depth_m"])], _color(0.2, 0.7, 1.0))]))  # fmt: skip
        elif e["kind"] == "landing":
            text = f"landing {fr}: offset ({e['x_m']:.2f}, {e['y_m']:.2f}) m"
            add(t_s, "/scene", {"deletions": [], "entities": [_entity(
                t_s, "world", f"landed-{fr}",
                cylinders=[_cylinder(e["x_m"], e["y_m"], -depth + 0.4, 0.5, 0.8, _color(1.0, 0.2, 0.2))])]})  # fmt: skip
        else:  # a reply lost or garbled
            text = f"reply {e['kind']} {fr}: slant range {e['slant_range_m']:.1f} m"
        level = 2 if e["kind"] in ("fix", "landing") else 3  # INFO, or WARNING
        add(t_s, "/log", {"timestamp": _stamp(t_s), "level": level, "message": text, "name": "fleet",
                          "file": "", "line": 0})  # fmt: skip
        if k + 1 == len(ev_rows) or ev_rows[k + 1]["time_s"] != t_s:  # last event at t_s
            add(t_s, "/events", {"time_s": t_s, "events": bundle})
            if pings:
                add(t_s, "/acoustics", {"deletions": [], "entities": pings})

    msgs.sort(key=lambda m: (m[0], m[1]))
    counts: dict[str, int] = {}
    with open(path, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        w.start(profile="", library=f"fleet {__version__}")
        schema_ids = {
            f"foxglove.{n}": w.register_schema(name=f"foxglove.{n}", encoding="jsonschema",
                                               data=json.dumps(foxglove_schema(n)).encode())
            for n in FOXGLOVE
        }  # fmt: skip
        for s in (VEHICLE_STATES_SCHEMA, EVENTS_SCHEMA):
            schema_ids[s["title"]] = w.register_schema(name=s["title"], encoding="jsonschema", data=json.dumps(s).encode())
        topic_schema = {"/tf": "foxglove.FrameTransforms", "/scene": "foxglove.SceneUpdate",
                        "/acoustics": "foxglove.SceneUpdate", "/log": "foxglove.Log", "/events": "fleet.Events"}  # fmt: skip
        channels: dict[str, int] = {}
        for log_time, _, topic, payload in msgs:
            if topic not in channels:
                sid = schema_ids[topic_schema.get(topic, "fleet.VehicleStates")]
                channels[topic] = w.register_channel(topic=topic, message_encoding="json", schema_id=sid)
            counts[topic] = counts.get(topic, 0) + 1
            w.add_message(channel_id=channels[topic], log_time=log_time, publish_time=log_time,
                          data=json.dumps(payload).encode(), sequence=counts[topic])  # fmt: skip
        w.finish()
    return counts
