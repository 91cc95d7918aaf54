"""What compiling costs a run, and whether it must: the compile-time constants (measured), the seconds to
compile a kernel and its features' helpers, and the lookups in numba's cache (:func:`kernel_cached`, the
run's very signature in the kernel's cache index; :func:`helpers_compiled`, the features' helpers found in
the cache directory).

Moved here from ``fleet.engine.budget``, which re-exports every name and prices the rest of a run.
"""

from __future__ import annotations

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
#: (numba names a cache file by the function's module file: a package's functions under ``__init__``)
HELPER_FILES = {"base": "kernel.move_vehicle__compiled", "channel": "events.deliver_fixes__compiled",
                "terrain": "__init__.descend__compiled", "ou": "currents.move_water__compiled",
                "profile": "currents._profile_part__compiled", "bodies": "broad.detect_contacts__compiled",
                "dynamic": "dynamic.integrate__compiled", "commands": "policies._kalman_act",
                "tracking": "policies._kalman_update__compiled",
                "faults": "faults.fix_lost__compiled"}  # fmt: skip


#: features whose compiled functions are called from Python, not inside the kernel: compiled on their first
#: use even when the kernel is cached
PYTHON_SIDE = ("tracking", "commands")


#: the features whose helpers a compile helper process compiles beside the rest (fleet.engine.precompile:
#: the channel's deliver_fixes, the broad phase's detect_contacts), and its start before it can: importing the
#: kernel's modules (0.51 s, `python -c "import fleet.engine.kernel"`)
HELPED = ("channel", "bodies")
HELPER_START_S = 0.5


def to_compile(scenario: Scenario, feats: tuple[str, ...], compiled: set[str],
               helped: bool = False) -> tuple[float, bool | None]:  # fmt: skip
    """(seconds of one core to compile what a run of ``scenario`` needs and the cache lacks, whether its kernel
    is cached): the kernel (:func:`kernel_cached`) with its helpers not in ``compiled``, and the functions it
    calls from Python (:data:`PYTHON_SIDE`) that are not; ``helped``: a compile helper takes its share."""
    cached = kernel_cached(scenario)
    if cached is not True:
        return compile_seconds(feats, compiled, helped), cached
    missing = [f for f in PYTHON_SIDE if f in feats and f not in compiled]
    return sum(HELPERS_S[f] for f in missing), not missing


def compile_seconds(feats: tuple[str, ...], compiled: set[str] | None = None, helped: bool = False) -> float:
    """Seconds to compile a kernel with these features that is not cached: its own part, and the helpers of
    each feature not in ``compiled`` (default: none are, an empty cache), on one core; ``helped``: with a
    compile helper process (fleet.engine.precompile) taking the :data:`HELPED` features' helpers on another,
    the longer of the two shares."""
    compiled = compiled or set()
    own = COMPILE_OWN_S + COMPILE_OWN_FEATURE_S * len(feats)
    parts = {f: HELPERS_S.get(f, 0.0) for f in ("base", *feats) if f not in compiled}
    total = own + sum(parts.values())
    side = sum(parts.get(f, 0.0) for f in HELPED)
    if not helped or side == 0.0:
        return total
    return max(total - side, side + HELPER_START_S)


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
    their signature up (:func:`step_cached`), without loading or compiling anything.
    """
    try:
        from fleet.engine import loop
        from fleet.engine.precompile import step_call

        return step_cached(step_call(loop.build_params(_small(scenario), types_only=True)))
    except Exception:  # an argument could not be built: say so, do not guess
        return None


def step_cached(args: tuple) -> bool | None:
    """Whether the step (:func:`fleet.engine.kernel.advance`) for these arguments is compiled in this process
    or in numba's cache index (None: cannot tell), without loading or compiling anything."""
    try:
        from fleet.engine.kernel import advance

        sig = tuple(advance.typeof_pyval(a) for a in args)
        if sig in advance.overloads:
            return True
        cache = advance._cache
        key = cache._index_key(sig, advance.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # numba's internals moved: say so, do not guess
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
