"""Write a recorded run as an MCAP file that Foxglove opens without extensions.

Channels (JSON encoding; log times are simulation times in nanoseconds):

* ``/tf`` (``foxglove.FrameTransforms``): at each time, the pose of every
  logged vehicle, frame ``t<trial>/v<vehicle>`` (its reference point, the
  body's lowest point), and of each logged trial's ship at its simulated
  position (wander and track), frame ``t<trial>/ship``, in the local metric
  frame ``world`` (x east, y north, z up, metres from the target area; the sea
  surface is z = 0).
* ``/scene`` (``foxglove.SceneUpdate``): the seafloor as a triangle list, the
  targets, each vehicle's own body mesh (frame-locked: the glider with its
  fins, a lander frame with its legs folded), the ships, and each body as it
  rests on the bottom (legs deployed) once it lands.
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
messages, and written as they are made, in time order (memory stays at the
size of the recorded frames).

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

STATE_FIELDS = ("x_m", "y_m", "depth_m", "offset_x_m", "offset_y_m", "est_offset_x_m", "est_offset_y_m",
                "fix_age_s", "dive_rate_mps", "cmd_vx_mps", "cmd_vy_mps", "ship_x_m", "ship_y_m")  # fmt: skip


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
    "Discrete events at one time: fixes delivered, landings, replies lost or garbled.",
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


def _triangles(mesh, color, x=0.0, y=0.0, z=0.0) -> dict:
    """A mesh as an indexed triangle list, its lowest point at (x, y, z)."""
    v = np.asarray(mesh.vertices, dtype=float)
    v = v - np.array([0.0, 0.0, v[:, 2].min()])
    pts = [{"x": float(a), "y": float(b), "z": float(c)} for a, b, c in np.round(v, 5)]
    return {"pose": _pose(x, y, z), "points": pts, "color": color, "colors": [],
            "indices": [int(i) for i in np.asarray(mesh.faces).ravel()]}  # fmt: skip


def _floor(scenario: Scenario, half_m: float, field) -> dict:
    """The seafloor as a triangle list: the bathymetry's mesh (``field``, the scenario's heightfield; None:
    flat) decimated to FLOOR_CELLS a side."""
    from fleet.physics.ocean.seafloor import Heightfield

    depth = scenario.ocean.depth_m
    if field is None:  # flat: a plain square around the deployment
        g = np.linspace(-half_m, half_m, FLOOR_CELLS + 1)
        field = Heightfield(-half_m, -half_m, float(g[1] - g[0]), np.full((g.size, g.size), depth))
    mesh = field.to_mesh(max_cells=FLOOR_CELLS)
    pts = [{"x": float(x), "y": float(y), "z": float(z)} for x, y, z in mesh.vertices[mesh.faces.ravel()]]
    return {"pose": _pose(), "points": pts, "color": _color(0.55, 0.45, 0.3, 0.9), "colors": [], "indices": []}


#: body colours by group (cycled)
PALETTE = ((1.0, 0.6, 0.0), (0.2, 0.6, 1.0), (0.8, 0.3, 0.8), (0.3, 0.8, 0.4), (0.9, 0.9, 0.2))


class _Out:
    """Messages to an MCAP writer, registered channel by channel, counted."""

    TOPIC_SCHEMA = {"/tf": "foxglove.FrameTransforms", "/scene": "foxglove.SceneUpdate",
                    "/acoustics": "foxglove.SceneUpdate", "/log": "foxglove.Log", "/events": "fleet.Events"}  # fmt: skip

    def __init__(self, f):
        from mcap.writer import CompressionType, Writer

        from fleet import __version__

        self.w = Writer(f, compression=CompressionType.ZSTD)
        self.w.start(profile="", library=f"fleet {__version__}")
        self.schemas = {
            f"foxglove.{n}": self.w.register_schema(name=f"foxglove.{n}", encoding="jsonschema",
                                                    data=json.dumps(foxglove_schema(n)).encode())
            for n in FOXGLOVE
        }  # fmt: skip
        for sch in (VEHICLE_STATES_SCHEMA, EVENTS_SCHEMA):
            self.schemas[sch["title"]] = self.w.register_schema(name=sch["title"], encoding="jsonschema",
                                                                data=json.dumps(sch).encode())  # fmt: skip
        self.channels: dict[str, int] = {}
        self.counts: dict[str, int] = {}

    def add(self, t_s: float, topic: str, payload: dict) -> None:
        if topic not in self.channels:
            sid = self.schemas[self.TOPIC_SCHEMA.get(topic, "fleet.VehicleStates")]
            self.channels[topic] = self.w.register_channel(topic=topic, message_encoding="json", schema_id=sid)
        self.counts[topic] = self.counts.get(topic, 0) + 1
        ns = int(round(t_s * 1e9))
        self.w.add_message(channel_id=self.channels[topic], log_time=ns, publish_time=ns,
                           data=json.dumps(payload).encode(), sequence=self.counts[topic])  # fmt: skip


def _transform(t_s: float, child: str, x: float, y: float, z: float) -> dict:
    return {"timestamp": _stamp(t_s), "parent_frame_id": "world", "child_frame_id": child,
            "translation": {"x": x, "y": y, "z": z}, "rotation": IDENTITY}  # fmt: skip


def write_mcap(path: str | Path, scenario: Scenario, trajectories, events) -> dict:
    """Write ``trajectories`` and ``events`` (from :class:`fleet.io.record.Recorder`), in time order.

    Returns counts of messages per topic.
    """
    from fleet.engine.params import build_meshes
    from fleet.physics.ocean.seafloor import build_heightfield
    from fleet.physics.ship import build_plan

    plan = build_plan(scenario)
    depth = scenario.ocean.depth_m
    field = build_heightfield(scenario.ocean.seafloor, depth, scenario.site)
    meshes = build_meshes(scenario, field)
    extent = float(np.nanmax(np.abs(trajectories[["x_m", "y_m"]].to_numpy()))) if len(trajectories) else 0.0
    half = max(50.0, 1.2 * extent, 1.2 * float(np.max(np.abs(plan.target_m))))
    keys = trajectories[["trial", "vehicle"]].drop_duplicates().to_numpy()
    frame = {(int(t), int(v)): f"t{int(t)}/v{int(v)}" for t, v in keys}
    trials = sorted({int(t) for t, _ in keys})
    group_of = np.repeat(np.arange(len(scenario.fleet)), [g.count for g in scenario.fleet.values()])
    colour = lambda v: _color(*PALETTE[int(group_of[v]) % len(PALETTE)])  # noqa: E731
    with open(path, "wb") as f:
        out = _Out(f)
        first = trajectories.sort_values("time_s", kind="stable").drop_duplicates("trial")
        ship0 = {int(r.trial): (float(r.ship_x_m), float(r.ship_y_m)) for r in first.itertuples()}
        out.add(0.0, "/tf", {"transforms": [_transform(0.0, f"t{t}/ship", *ship0.get(t, (0.0, 0.0)), 0.0)
                                            for t in trials]})  # fmt: skip
        scene = [
            _entity(0.0, "world", "seafloor", triangles=[_floor(scenario, half, field)]),
            _entity(0.0, "world", "targets", cylinders=[
                _cylinder(tx, ty, -depth + 0.5, 2 * scenario.scoring.tolerance_m, 1.0, _color(0.1, 0.8, 0.2, 0.5))
                for tx, ty in np.unique(plan.target_m, axis=0)]),
        ]  # fmt: skip
        for t in trials:
            scene.append(_entity(0.0, f"t{t}/ship", f"ship-t{t}", locked=True, cubes=[
                {"pose": _pose(0, 0, 2.0), "size": {"x": 60.0, "y": 12.0, "z": 4.0}, "color": _color(0.8, 0.8, 0.85)}]))  # fmt: skip
        for (_, v), fr in frame.items():
            body = meshes.meshes[meshes.folded[v]]
            scene.append(_entity(0.0, fr, f"body-{fr}", locked=True, triangles=[_triangles(body, colour(v))]))
        out.add(0.0, "/scene", {"deletions": [], "entities": scene})
        _write_steps(out, trajectories, events, frame, meshes, colour)
        out.w.finish()
    return out.counts


def _write_steps(out: _Out, trajectories, events, frame: dict, meshes, colour) -> None:
    """Every time's transforms and states, then its events, merged in time order."""
    traj = trajectories.sort_values(["time_s", "trial", "vehicle"], kind="stable")
    cols = {c: traj[c].tolist() for c in ("time_s", "trial", "vehicle", "group", *STATE_FIELDS)}
    times = traj["time_s"].to_numpy()
    starts = np.flatnonzero(np.r_[True, times[1:] != times[:-1]]).tolist() + [len(times)]
    ev_rows = events.sort_values(["time_s", "trial", "vehicle"], kind="stable").to_dict("records")
    ev_times = [e["time_s"] for e in ev_rows]
    ship: dict[int, tuple[float, float]] = {}
    e = 0
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        t_s = cols["time_s"][a]
        while e < len(ev_rows) and ev_times[e] < t_s:
            e = _write_events(out, ev_rows, e, frame, ship, meshes, colour)
        tfs, by_trial = [], {}
        for r in range(a, b):
            trial, veh = cols["trial"][r], cols["vehicle"][r]
            tfs.append(_transform(t_s, frame[(trial, veh)], cols["x_m"][r], cols["y_m"][r], -cols["depth_m"][r]))
            state = {"vehicle": veh, "group": cols["group"][r]}
            for k in STATE_FIELDS:
                val = cols[k][r]
                state[k] = None if val != val else val  # JSON has no NaN
            by_trial.setdefault(trial, []).append(state)
            ship[trial] = (cols["ship_x_m"][r], cols["ship_y_m"][r])
        tfs += [_transform(t_s, f"t{trial}/ship", *ship[trial], 0.0) for trial in by_trial]
        out.add(t_s, "/tf", {"transforms": tfs})
        for trial, vehicles in by_trial.items():
            out.add(t_s, f"/t{trial}/state", {"time_s": t_s, "trial": trial, "vehicles": vehicles})
    while e < len(ev_rows):
        e = _write_events(out, ev_rows, e, frame, ship, meshes, colour)


def _write_events(out: _Out, ev_rows: list, e: int, frame: dict, ship: dict, meshes, colour) -> int:
    """The events at ev_rows[e]'s time: log lines, ping lines, landed bodies, one bundle. Returns the next index."""
    t_s = ev_rows[e]["time_s"]
    bundle, pings = [], []
    while e < len(ev_rows) and ev_rows[e]["time_s"] == t_s:
        ev = ev_rows[e]
        fr = frame[(ev["trial"], ev["vehicle"])]
        bundle.append(ev)
        if ev["kind"] == "fix":
            text = f"fix {fr}: slant range {ev['slant_range_m']:.1f} m"
            sx, sy = ship.get(ev["trial"], (0.0, 0.0))
            pings.append(_entity(t_s, "world", f"ping-{fr}", PING_LINE_S, lines=[
                _line([(sx, sy, 0.0), (ev["x_m"], ev["y_m"], -ev["depth_m"])], _color(0.2, 0.7, 1.0))]))  # fmt: skip
        elif ev["kind"] == "landing":
            text = f"landing {fr}: offset ({ev['x_m']:.2f}, {ev['y_m']:.2f}) m"
            rest = meshes.meshes[meshes.deployed[ev["vehicle"]]]
            out.add(t_s, "/scene", {"deletions": [{"timestamp": _stamp(t_s), "type": 0, "id": f"body-{fr}"}],
                                    "entities": [_entity(t_s, "world", f"landed-{fr}", triangles=[
                                        _triangles(rest, colour(ev["vehicle"]), ev["x_m"], ev["y_m"], -ev["depth_m"])])]})  # fmt: skip
        else:  # a reply lost or garbled
            text = f"reply {ev['kind']} {fr}: slant range {ev['slant_range_m']:.1f} m"
        level = 2 if ev["kind"] in ("fix", "landing") else 3  # INFO, or WARNING
        out.add(t_s, "/log", {"timestamp": _stamp(t_s), "level": level, "message": text, "name": "fleet",
                              "file": "", "line": 0})  # fmt: skip
        e += 1
    out.add(t_s, "/events", {"time_s": t_s, "events": bundle})
    if pings:
        out.add(t_s, "/acoustics", {"deletions": [], "entities": pings})
    return e
