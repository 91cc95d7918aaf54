"""What compiling costs a run, and whether it must: the compile-time constants (measured), the seconds to
compile a kernel and its features' helpers, and the lookups in numba's cache (:func:`kernel_cached`, the
run's very signature in the kernel's cache index; :func:`helpers_compiled`, the features' helpers found in
the cache directory).

Moved here from ``fleet.engine.budget``, which re-exports every name and prices the rest of a run.
"""

from __future__ import annotations

import numpy as np

from fleet.scenario.schema import Scenario

#: compiling a kernel that is not cached: its own part (typing the step with its records, LLVM on the inlined
#: whole), and the helpers of each feature when no earlier kernel compiled them. Measured from empty caches as
#: process time: first 4.5 s for the study's kernel, 9.1 with collisions, 18.7 with the channel too, 6.6 on
#: terrain, 10.6 for the dynamic model, 8.4 for the kalman policy, 13.7 for the tracked lander on the site;
#: re-measured 2026-12 (issue 27, benchmarks/estimates.py --cold, the process time less the warm run's):
#: 3.1 s for the default scenario's kernel (6.1 - 3.0), 5.6 for fleet/row_drop_5s's with collisions
#: (7.8 - 2.2), 8.8 for fleet/row_of_8_staggered's with the channel too (10.8 - 2.0). The own part, base,
#: bodies and channel are fitted to those three; the features not re-measured keep their first figures times
#: 0.6, the three kernels' ratio of now to then (0.69, 0.62, 0.47)
COMPILE_OWN_S = 1.2
COMPILE_OWN_FEATURE_S = 0.3
HELPERS_S = {"base": 1.9, "channel": 2.9, "terrain": 1.0, "ou": 0.2, "profile": 0.1, "bodies": 2.2,
             "dynamic": 3.4, "commands": 2.0, "tracking": 1.4, "faults": 0.6}  # fmt: skip
#: a helper of each feature whose cache file tells that the feature's helpers were compiled
HELPER_FILES = {"base": "kernel.move_vehicle__compiled", "channel": "channel.deliver_fixes__compiled",
                "terrain": "landing.descend__compiled", "ou": "currents.move_water__compiled",
                "profile": "currents._profile_part__compiled", "bodies": "broad.detect_contacts__compiled",
                "dynamic": "dynamic.integrate__compiled", "commands": "policies._kalman_act",
                "tracking": "policies._kalman_update__compiled",
                "faults": "faults.fix_lost__compiled"}  # fmt: skip


#: features whose compiled functions are called from Python, not inside the kernel: compiled on their first
#: use even when the kernel is cached
PYTHON_SIDE = ("tracking", "commands")


def to_compile(scenario: Scenario, feats: tuple[str, ...], compiled: set[str]) -> tuple[float, bool | None]:
    """(seconds of one core to compile what a run of ``scenario`` needs and the cache lacks, whether its kernel
    is cached): the kernel (:func:`kernel_cached`) with its helpers not in ``compiled``, and the functions it
    calls from Python (:data:`PYTHON_SIDE`) that are not."""
    cached = kernel_cached(scenario)
    if cached is not True:
        return compile_seconds(feats, compiled), cached
    missing = [f for f in PYTHON_SIDE if f in feats and f not in compiled]
    return sum(HELPERS_S[f] for f in missing), not missing


def compile_seconds(feats: tuple[str, ...], compiled: set[str] | None = None) -> float:
    """Seconds (one core) to compile a kernel with these features that is not cached: its own part, and the
    helpers of each feature not in ``compiled`` (default: none are, an empty cache)."""
    compiled = compiled or set()
    own = COMPILE_OWN_S + COMPILE_OWN_FEATURE_S * len(feats)
    return own + sum(HELPERS_S.get(f, 0.0) for f in ("base", *feats) if f not in compiled)


def helpers_compiled(where=None) -> set[str]:
    """The features whose helpers the kernel cache holds (:data:`HELPER_FILES` found in it)."""
    from fleet.engine.cache import cache_dir

    root = where or cache_dir()
    try:
        have = {f.name.split("-")[0] for f in root.rglob("*.nbi")}  # <module>.<function>-<line>.pyXY.nbi
    except OSError:
        return set()
    return {f for f, helper in HELPER_FILES.items() if helper in have}


def kernel_cached(scenario: Scenario) -> bool | None:
    """Whether the compiled step this scenario's run calls is in numba's cache (None: cannot tell).

    Builds the first block's arguments as :func:`fleet.engine.loop.rollout`
    passes them (one trial: the types do not depend on the count) and looks
    their signature up in the index of the kernel's cache file, without
    loading or compiling anything.
    """
    try:
        from fleet.engine import loop
        from fleet.engine.draws import as_rows, take
        from fleet.engine.kernel import advance
        from fleet.physics.contact import Candidates

        params = loop.build_params(_small(scenario))
        streams = loop.Streams.for_block(params.seed, 0)
        state = loop.initial_state(params, 1, streams)
        cand = Candidates.empty(1, params.vehicles)
        commands = np.zeros((1, params.vehicles, 2)) if (params.commanded.any() or _cameras(scenario)) else None
        args = (0, 1, params.kernel, state.kernel, cand, as_rows(take(streams)), commands, False)
        sig = tuple(advance.typeof_pyval(a) for a in args)
        cache = advance._cache
        key = cache._index_key(sig, advance.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # numba's internals moved, or an argument could not be built: say so, do not guess
        return None


def _small(scenario: Scenario) -> Scenario:
    """The scenario with one trial and at most two vehicles per group: the kernel's argument types are those of
    the scenario itself (they do not depend on the counts), its records a fraction of the size."""
    from fleet.scenario import validate_data

    data = scenario.model_dump(mode="json")
    data["trials"] = 1
    for g in data["fleet"].values():
        g["count"] = min(int(g["count"]), 2)
    try:
        return validate_data(Scenario, data, "<estimate>")
    except Exception:
        return scenario.model_copy(update={"trials": 1})


def _cameras(scenario: Scenario) -> bool:
    return any("camera" in g.control.law for g in scenario.fleet.values())
