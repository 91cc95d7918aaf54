"""The PettingZoo environment: conformance, determinism over an episode, equality with fleet run, bad input."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test

from fleet.api import simulate
from fleet.env import BatchedFleetEnv, glider_fleet_v0
from fleet.env.core import load
from fleet.guidance.observation import OBS_DIM, OBS_FIELDS
from tests.conftest import SCENARIOS

ROW = SCENARIOS / "fleet" / "row_of_8_staggered.yaml"
# the row of 8 on the shared channel, 300 m deep: an episode ends within 1,000 steps
SHALLOW = {"ocean.depth_m": 300.0, "navigation.max_range_m": 1500.0}
ROW_DROPS = SCENARIOS / "fleet" / "row_drop_5s.yaml"  # bodies in contact (collision checks on)


def _episode(env, seed, actions_rng_seed=0, steps=None):
    """Run an episode with seeded random actions; return the list of (obs, rewards, terms, truncs)."""
    rng = np.random.default_rng(actions_rng_seed)
    obs, _ = env.reset(seed=seed)
    out = [(obs, {}, {}, {})]
    k = 0
    while env.agents and (steps is None or k < steps):
        acts = {a: rng.uniform(-0.3, 0.3, 2).astype(np.float32) for a in env.agents}
        obs, rew, term, trunc, _ = env.step(acts)
        out.append((obs, rew, term, trunc))
        k += 1
    return out


def _same(a, b) -> bool:
    if len(a) != len(b):
        return False
    for (o1, r1, t1, u1), (o2, r2, t2, u2) in zip(a, b, strict=True):
        if o1.keys() != o2.keys() or r1 != r2 or t1 != t2 or u1 != u2:
            return False
        if any(not np.array_equal(o1[k], o2[k]) for k in o1):
            return False
    return True


def test_parallel_api_conformance():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the API test's warnings (missing agents, unbounded spaces) fail it
        parallel_api_test(env, num_cycles=1000)


def test_aec_api_conformance():
    env = glider_fleet_v0.env(ROW, SHALLOW)
    api_test(env, num_cycles=1000)


def test_episode_ends_with_every_agent_terminated_and_rewarded_by_its_landing_error():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    obs, _ = env.reset(seed=5)
    finished, landing_reward = {}, {}
    while env.agents:
        obs, rew, term, trunc, infos = env.step({a: np.zeros(2, np.float32) for a in env.agents})
        for a in term:
            if term[a]:
                finished[a] = infos[a]["landing"]
                landing_reward[a] = rew[a]
                assert not trunc[a]
    assert sorted(finished) == sorted(env.possible_agents)
    for a, rec in finished.items():
        # no contacts in this scenario (targets 100 m apart): the reward is minus the landing error
        assert landing_reward[a] == pytest.approx(-rec["error_m"], abs=1e-9)
        assert rec["error_m"] > 0
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step({})


def test_same_seed_same_actions_same_episode_to_the_end():
    a = _episode(glider_fleet_v0.parallel_env(ROW, SHALLOW), seed=11)
    b = _episode(glider_fleet_v0.parallel_env(ROW, SHALLOW), seed=11)
    c = _episode(glider_fleet_v0.parallel_env(ROW, SHALLOW), seed=12)
    assert len(a) > 300  # a whole episode, not one step
    assert _same(a, b)
    assert not _same(a, c)


def test_unseeded_resets_draw_new_episodes_reproducibly():
    e1, e2 = glider_fleet_v0.parallel_env(ROW, SHALLOW), glider_fleet_v0.parallel_env(ROW, SHALLOW)

    def after_200_steps(env):
        env.reset()
        for _ in range(200):
            obs, *_ = env.step({a: np.zeros(2) for a in env.agents})
        return obs["glider_0"]

    first = [after_200_steps(e1) for _ in range(2)]
    second = [after_200_steps(e2) for _ in range(2)]
    assert all(np.array_equal(a, b) for a, b in zip(first, second, strict=True))  # fresh envs repeat
    assert not np.array_equal(first[0], first[1])  # each unseeded reset is a new episode


def test_zero_actions_reproduce_fleet_run_without_steering():
    """Physics, channel and landing are fleet run's: the same seed, the same landings, bit for bit."""
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    env.reset(seed=7)
    while env.agents:
        env.step({a: np.zeros(2) for a in env.agents})
    sc = load(ROW, {**SHALLOW, "fleet.glider.control.law": "none"})
    res = simulate(sc, trials=1, seed=7)
    truth = env.engine_state.vehicles
    land = res.landings.sort_values("vehicle")
    assert np.array_equal(truth.pos_m[0, :, 0], land.x_m.to_numpy())
    assert np.array_equal(truth.pos_m[0, :, 1], land.y_m.to_numpy())
    assert np.array_equal(truth.landing_time_s[0], land.landing_time_s.to_numpy())
    assert np.array_equal(truth.fixes[0], land.fixes.to_numpy())


def test_observation_fields_follow_the_contract():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    assert env.observation_fields == OBS_FIELDS
    env.reset(seed=2)
    for _ in range(260):
        obs, *_ = env.step({a: np.zeros(2) for a in env.agents})
    truth = env.engine_state.vehicles
    t = env.time_s
    o = obs["glider_0"]
    assert o.dtype == np.float32 and env.observation_space("glider_0").contains(o)
    assert o[3] == truth.fixes[0, 0] > 0
    assert o[2] == pytest.approx(t - truth.fix_valid_s[0, 0], abs=1e-3)
    assert o[4] == pytest.approx(truth.depth_m[0, 0], rel=1e-6)
    assert o[5] == pytest.approx(300.0 - truth.depth_m[0, 0], abs=1e-3)  # within the altimeter's 100 m
    assert o[7] == pytest.approx(t - env.params.drop_s[0])
    # the held fix is within a few metres of the true offset (HiPAP 500 at < 300 m), but not equal to it
    true_off = truth.pos_m[0, 0] - env.params.target_m[0]
    assert 0 < np.hypot(*(o[:2] - true_off)) < 5.0
    # a glider still on deck (dropped 60 s apart: glider_7 at 420 s)
    env.reset(seed=2)
    o7 = env.step({a: np.zeros(2) for a in env.agents})[0]["glider_7"]
    assert o7[7] < 0 and o7[5] == -1.0 and o7[3] == 0


def test_neighbours_are_the_nearest_fixes_relative_to_own():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW, neighbours=2)
    assert env.observation_space("glider_0").shape == (len(OBS_FIELDS) + 6,)
    env.reset(seed=2)
    for _ in range(400):  # gliders 2, 3 and 4 (dropped at 120, 180, 240 s) are falling
        obs, *_ = env.step({a: np.zeros(2) for a in env.agents})
    o = obs["glider_3"]
    own = o[:2] + env.params.target_m[3]
    for k, neighbour in ((0, 2), (1, 4)):  # targets 100 m apart on a line: 2 and 4 are nearest to 3
        other = obs[f"glider_{neighbour}"][:2] + env.params.target_m[neighbour]
        rel = o[OBS_DIM + 3 * k: OBS_DIM + 2 + 3 * k]
        assert np.hypot(*rel) == pytest.approx(np.hypot(*(other - own)), abs=1e-2)
        assert o[OBS_DIM + 2 + 3 * k] >= 0


def test_global_state_holds_the_truth():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    env.reset(seed=2)
    for _ in range(100):
        env.step({a: np.full(2, 0.2) for a in env.agents})
    s = env.state()
    assert s.shape == env.state_space.shape and len(env.state_fields) == s.size
    truth = env.engine_state
    off = truth.vehicles.pos_m[0] - env.params.target_m
    per = s[:-2].reshape(8, -1)
    assert np.allclose(per[:, 0:2], off, atol=1e-3)
    falling = truth.vehicles.status[0] == 0
    assert falling.sum() >= 2  # gliders 0 and 1 (dropped at 0 and 60 s) are in the water at 100 s
    assert np.allclose(per[:, 3:5][falling], 0.2, atol=1e-6)  # the commanded 0.2 m/s per axis, unsaturated
    assert np.allclose(s[-2:], truth.ship.pos_m[0], atol=1e-3)


def test_actions_are_clipped_to_the_action_space():
    env = glider_fleet_v0.parallel_env(ROW, {**SHALLOW, "fleet.glider.max_lateral_speed_mps": 0.25})
    space = env.action_space("glider_0")
    assert np.allclose(space.high, 0.25)
    env.reset(seed=1)
    env.step({a: np.array([5.0, -5.0]) for a in env.agents})
    v = env.engine_state.vehicles.vel_mps[0, 0]
    assert np.allclose(np.abs(v), 0.25 / np.sqrt(2.0))  # clipped per axis, then saturated in magnitude


@pytest.mark.parametrize(
    ("action", "match"),
    [(np.zeros(3), "shape"), (np.array([np.nan, 0.0]), "NaN"), (np.array([np.inf, 0.0]), "NaN")],
)
def test_bad_actions_raise_and_leave_the_state_unchanged(action, match):
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    ref = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    env.reset(seed=4)
    ref.reset(seed=4)
    zero = {a: np.zeros(2) for a in env.agents}
    env.step(zero)
    ref.step(zero)
    with pytest.raises(ValueError, match=match):
        env.step({**zero, "glider_1": action})
    with pytest.raises(ValueError, match="unknown agent"):
        env.step({"nobody": np.zeros(2)})
    assert env.engine_state.step == ref.engine_state.step
    assert env.engine_state.kernel.vehicles.tobytes() == ref.engine_state.kernel.vehicles.tobytes()
    for _ in range(30):
        a = env.step(zero)
        b = ref.step(zero)
    assert all(np.array_equal(a[0][k], b[0][k]) for k in a[0]) and a[1] == b[1]
    assert env.engine_state.kernel.vehicles.tobytes() == ref.engine_state.kernel.vehicles.tobytes()


def test_an_action_for_a_landed_agent_is_an_error():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    env.reset(seed=5)
    while "glider_0" in env.agents:
        env.step({a: np.zeros(2) for a in env.agents})
    with pytest.raises(ValueError, match="already landed"):
        env.step({a: np.zeros(2) for a in [*env.agents, "glider_0"]})


def test_seeded_reset_reseeds_the_unseeded_ones():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)

    def next_unseeded(seed):
        env.reset(seed=seed)
        env.reset()
        for _ in range(150):
            obs, *_ = env.step({a: np.zeros(2) for a in env.agents})
        return obs["glider_0"]

    assert np.array_equal(next_unseeded(1), next_unseeded(1))
    assert not np.array_equal(next_unseeded(1), next_unseeded(2))


def test_step_before_reset_and_unknown_render_mode_are_errors():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})
    with pytest.raises(ValueError, match="render_mode"):
        glider_fleet_v0.parallel_env(ROW, SHALLOW, render_mode="human")
    with pytest.raises(ValueError, match="no group 'nope'"):
        glider_fleet_v0.parallel_env(ROW, SHALLOW, controlled_groups=["nope"])


def test_pickled_mid_episode_continues_identically():
    env = glider_fleet_v0.parallel_env(ROW_DROPS, {"ocean.depth_m": 200.0})
    env.reset(seed=3)
    for _ in range(50):
        env.step({a: np.full(2, 0.01) for a in env.agents})
    twin = pickle.loads(pickle.dumps(env))
    a = _episode_tail(env)
    b = _episode_tail(twin)
    assert _same(a, b)


def _episode_tail(env):
    out = []
    while env.agents:
        obs, rew, term, trunc, _ = env.step({a: np.full(2, -0.01) for a in env.agents})
        out.append((obs, rew, term, trunc))
    return out


def test_contacts_are_penalised():
    env = glider_fleet_v0.parallel_env(ROW_DROPS, {"ocean.depth_m": 200.0}, collision_penalty=7.0)
    env.reset(seed=3)
    penalised = 0
    while env.agents:
        _, rew, term, _, infos = env.step({a: np.zeros(2) for a in env.agents})
        for a, info in infos.items():
            if "contacts" in info and not term[a]:
                assert rew[a] == pytest.approx(-7.0 * info["contacts"])
                penalised += 1
    assert penalised > 0  # bodies released 5 s apart at one point touch in the water


def test_dense_reward_sums_to_the_distance_closed():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW, dense_reward=True, collision_penalty=0.0)
    env.reset(seed=6)
    total = dict.fromkeys(env.possible_agents, 0.0)
    errors = {}
    while env.agents:
        _, rew, term, _, infos = env.step({a: np.full(2, 0.05) for a in env.agents})
        for a, r in rew.items():
            total[a] += r
            if term[a]:
                errors[a] = infos[a]["landing"]["error_m"]
    # released over the target (distance 0): shaping sums to -error, the landing adds -error
    for a in env.possible_agents:
        assert total[a] == pytest.approx(-2 * errors[a], abs=1e-6)


def test_render_draws_the_plan_view():
    env = glider_fleet_v0.parallel_env(ROW, SHALLOW, render_mode="rgb_array")
    env.reset(seed=1)
    for _ in range(200):
        env.step({a: np.zeros(2) for a in env.agents})
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 10  # not a blank canvas


def test_supersuit_black_death_and_vector_env():
    import supersuit as ss

    env = glider_fleet_v0.parallel_env(ROW, SHALLOW)
    vec = ss.pettingzoo_env_to_vec_env_v1(ss.black_death_v3(env))
    obs, _ = vec.reset(seed=3)
    assert obs.shape == (8, len(OBS_FIELDS))
    landed_zero = False
    for _ in range(2000):
        if not env.agents:
            break  # SuperSuit 3.11's black_death_v3 never reports the end (see docs/env.md): stop here
        gone = [i for i, a in enumerate(env.possible_agents) if a not in env.agents]  # before this step
        obs, rew, term, trunc, infos = vec.step(np.zeros((8, 2), np.float32))
        if gone:
            assert np.all(obs[gone] == 0) and np.all(rew[gone] == 0)
            landed_zero = True
    assert landed_zero and not env.agents


def test_batched_env_matches_fleet_run_and_checks_its_input():
    b = BatchedFleetEnv(ROW, 4, SHALLOW)
    obs = b.reset(seed=9)
    assert obs.shape == (4, 8, len(OBS_FIELDS)) and obs.dtype == np.float32
    with pytest.raises(ValueError, match="shape"):
        b.step(np.zeros((4, 7, 2)))
    with pytest.raises(ValueError, match="NaN"):
        b.step(np.full((4, 8, 2), np.nan))
    total = np.zeros((4, 8))
    while not b.done:
        obs, rew, term, trunc, infos = b.step(np.zeros((4, 8, 2)))
        total += rew
    with pytest.raises(RuntimeError, match="over"):
        b.step(np.zeros((4, 8, 2)))
    # episode e is the one-trial run of seed 9 + e (each episode has streams of its own)
    sc = load(ROW, {**SHALLOW, "fleet.glider.control.law": "none"})
    err = np.stack([simulate(sc, trials=1, seed=9 + e).landings.sort_values("vehicle").error_m.to_numpy()
                    for e in range(4)])  # fmt: skip
    assert np.array_equal(infos["landing_error_m"], err)
    assert np.allclose(total, -err)
    assert b.state().shape == (4, b.state_dim)


def test_the_kalman_policy_drives_the_envs_as_it_drives_fleet_evaluate():
    """The same policy on the env's float32 observations lands where fleet evaluate's lands (same seed, same limit)."""
    from fleet.api import evaluate
    from fleet.env.glider_fleet_v0 import EnvPolicy

    ov = {"ocean.depth_m": 1000.0, "ocean.current.kind": ["white", "profile"], "ocean.current.profile.depths_m": [0.0],
          "ocean.current.profile.east_mps": [0.05], "ocean.current.profile.north_mps": [0.0],
          "fleet.glider.max_lateral_speed_mps": 0.5}  # fmt: skip
    b = BatchedFleetEnv(None, 64, ov)
    obs = b.reset(seed=1)
    policy = b.policy("kalman")
    while not b.done:
        obs, rew, term, trunc, infos = b.step(policy.act(obs))
    in_env = infos["landing_error_m"][:, 0]
    for e in (0, 17, 63):  # episode e: the one-trial run of seed 1 + e
        ref = evaluate("kalman", load(None, ov), trials=1, seed=1 + e).landings.error_m.iloc[0]
        assert in_env[e] == pytest.approx(ref, abs=1e-3)  # float32 observations: not bit for bit
    assert np.sqrt(np.mean(in_env**2)) < 0.1 * 0.05 * 1000  # against 50 m of drift
    env = glider_fleet_v0.parallel_env(None, ov)
    obs, _ = env.reset(seed=1)
    pol = EnvPolicy("kalman", env)
    while env.agents:
        obs, rew, term, trunc, infos = env.step(pol(obs))
    one = evaluate("kalman", load(None, ov), trials=1, seed=1).landings.error_m.iloc[0]  # the episode's own block
    assert infos["glider_0"]["landing"]["error_m"] == pytest.approx(one, abs=1e-3)


RR = SCENARIOS / "fleet" / "row_of_8_round_robin.yaml"
RR_SHALLOW = {"ocean.depth_m": 1000.0, "navigation.max_range_m": 3000.0}


def test_ship_agent_conforms_and_is_obeyed():
    from fleet.env.glider_fleet_v0 import SHIP

    env = glider_fleet_v0.parallel_env(RR, RR_SHALLOW, ship_agent=True)
    assert env.possible_agents[-1] == SHIP and env.action_space(SHIP).n == 8
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(env, num_cycles=1000)
    assert env.max_cycles == 1000  # PettingZoo's API test sets max_cycles (its convention): back to the scenario's
    env.max_cycles = None
    # a ship that only ever asks glider 0: nobody else is fixed while glider 0 falls
    obs, _ = env.reset(seed=1)
    team = 0.0
    while env.agents:
        acts = {a: np.zeros(2) for a in env.agents if a != SHIP}
        if SHIP in env.agents:
            acts[SHIP] = 0
        obs, rew, term, trunc, _ = env.step(acts)
        team += rew.get(SHIP, 0.0)
        if SHIP in obs and env.engine_state.vehicles.status[0, 0] == 0:
            assert env.engine_state.vehicles.fixes[0, 1:].sum() == 0
    assert term[SHIP] and env.engine_state.vehicles.fixes[0, 0] > 500
    errors = np.hypot(*(env.engine_state.vehicles.pos_m[0] - env.params.target_m).T)
    assert team == pytest.approx(-errors.sum(), abs=1e-6)  # the ship's reward is the team's
    with pytest.raises(ValueError, match="vehicle index"):
        env.reset(seed=1)
        env.step({SHIP: 8})
    with pytest.raises(ValueError, match="two_way"):
        glider_fleet_v0.parallel_env(ROW, {**SHALLOW, "navigation.timing": "thesis_hold",
                                           "navigation.scheduler": None}, ship_agent=True)  # fmt: skip


def test_stalest_first_never_starves_the_fleet_for_an_unreachable_vehicle():
    """A vehicle outside the cone is never fixed; stalest-first must still serve the others as round robin does."""
    cone = {"ocean.depth_m": 1000.0, "ship.mode": "station", "navigation.cone_half_angle_deg": 35.0}
    fixes = {}
    for sched in ("round_robin", "stalest"):
        res = simulate(load(RR, {**cone, "navigation.scheduler": sched}), trials=20, seed=1)
        fixes[sched] = res.landings.groupby("vehicle").fixes.mean().to_numpy()
    assert fixes["round_robin"][-1] < 1  # the far one is (nearly) never fixed
    assert np.all(fixes["stalest"][:-1] > 0.8 * fixes["round_robin"][:-1])
    lossy = {"navigation.loss_probability_at_max_range": 0.9, "navigation.max_range_m": 4500.0}
    rr = simulate(load(RR, lossy), trials=100, seed=3, workers=2).summary
    st = simulate(load(RR, {**lossy, "navigation.scheduler": "stalest"}), trials=100, seed=3, workers=2).summary
    assert rr["fixes_lost_fraction"] > 0.1
    assert st["max_fix_interval_s"] <= rr["max_fix_interval_s"]
    assert st["mean_fix_age_s"] <= rr["mean_fix_age_s"]


def test_ship_baselines_pick_in_turn_and_the_stalest():
    from fleet.env.ship import RoundRobinShip, StalestShip

    # per vehicle: fix age, fixes, depth, falling, misses, time since asked; then the time
    obs = np.array([5.0, 3, 10, 1, 0, 5, -1.0, 0, 10, 1, 0, -1, 50.0, 2, 10, 0, 0, 50, 9.0, 4, 10, 1, 0, 9, 100.0])
    assert StalestShip()(obs) == 1  # never fixed first
    obs[6 + 4], obs[6 + 5] = 2, 1.0  # ... until it has missed twice: then by the time since asked (1 s)
    assert StalestShip()(obs) == 3  # the oldest fix of the falling (2 is not falling)
    rr = RoundRobinShip()
    assert [rr(obs) for _ in range(4)] == [0, 1, 3, 0]


def test_uncontrolled_groups_keep_their_scenario_laws(write):
    """Group a flies its own kalman law (run by the env's driver); only group b's vehicles are agents."""
    path = write("""\
schema_version: 2
name: two-groups
seed: 1
ocean:
  depth_m: 500.0
  current: {kind: [white, profile], sigma_m_per_sqrt_s: 0.1, profile: {depths_m: [0.0], east_mps: [0.05],
            north_mps: [0.0]}}
navigation: {timing: thesis_hold, bearing_sigma_deg: 0.4}
deployment: {targets: {layout: line, spacing_m: 50.0}}
collisions: {enabled: false}
fleet:
  a: {count: 2, model: basic, control: {law: kalman}}
  b: {count: 2, model: basic}
""")
    env = glider_fleet_v0.parallel_env(path, controlled_groups=["b"])
    assert env.possible_agents == ["b_0", "b_1"]
    env.reset(seed=3)
    while env.agents:
        env.step({ag: np.zeros(2) for ag in env.agents})
    err = np.hypot(*(env.engine_state.vehicles.pos_m[0] - env.params.target_m).T)
    assert np.all(err[:2] < 8.0)  # group a cancels the 0.05 m/s current itself
    assert np.all(err[2:] > 15.0)  # group b, uncommanded, drifts 0.05 x 500 = 25 m


POOL = SCENARIOS / "pool" / "prototype_drop.yaml"


@pytest.mark.filterwarnings("ignore:variable '.*' is not in scope")
@pytest.mark.parametrize("inner_loop", [True, False])
def test_dynamic_glider_agents_fly_lateral_velocity_or_fins(inner_loop):
    """A dynamic glider's agent commands a lateral velocity (its inner loop on; the box: its dive rate) or its
    two fin pairs (the loop off; the box: the servo's limit in rad). A constant east velocity moves it east
    of where zero actions land it; a constant east fin moves it the way the body answers a fin (G's sign:
    west, for the pool prototype)."""
    over = {"fleet.prototype.dynamic.inner_loop": inner_loop}
    env = glider_fleet_v0.parallel_env(POOL, over)
    agent = env.possible_agents[0]
    bound = float(env.action_space(agent).high[0])
    assert bound == pytest.approx(0.4 if inner_loop else np.radians(63.5), rel=1e-6)

    def landing(action):
        env.reset(seed=3)
        info = {}
        while env.agents:
            _, _, term, _, infos = env.step({a: np.asarray(action, np.float32) for a in env.agents})
            info = infos.get(agent, info)
        return info["landing"]["error_x_m"]

    still = landing([0.0, 0.0])
    pushed = landing([0.03 if inner_loop else 0.2, 0.0])
    gain = env._core.params.kernel.dynamic["ff"][0]
    moved = pushed - still
    assert abs(moved) > 0.05
    if inner_loop:
        assert moved > 0  # the inner loop delivers the velocity asked for, whatever the body's sign
    else:
        assert np.sign(moved) == np.sign(gain)  # a fin moves the body the body's way
