"""The cooperative tasks (fleet.env.tasks): the team reward is the array score, close drops collide, the ship
agent's lossy channel and its batched form."""

from __future__ import annotations

import numpy as np
import pytest

from fleet.env import BatchedFleetEnv, glider_fleet_v0
from fleet.env.ship import ShipBatch, StalestShip
from fleet.env.vector import SB3VecEnv
from fleet.guidance.observation import OBS_DIM
from fleet.metrics.scoring import array_scores

SHALLOW = {"ocean.depth_m": 300.0, "navigation.max_range_m": 1500.0}


def test_team_reward_is_the_array_score_given_to_every_agent_at_the_end_of_the_row():
    env = glider_fleet_v0.parallel_env(None, SHALLOW, task="array", collision_penalty=0.0)
    assert env.observation_space("glider_0").shape == (OBS_DIM + 6,)  # two neighbours' fixes
    env.reset(seed=2)
    landed_before_end, rewards = False, {}
    while env.agents:
        obs, rew, term, trunc, infos = env.step({a: np.zeros(2) for a in env.agents})
        if env.agents and len(env.agents) == 8 and (env.engine_state.vehicles.status[0] == 1).any():
            landed_before_end = True  # a landed glider is still an agent: the row is not over
        rewards = rew
    assert landed_before_end and all(term.values()) and len(term) == 8
    pos = env.engine_state.vehicles.pos_m[0]
    s = array_scores(env.params.target_m, pos[None], 100.0, 0.0)
    team = float(s["neighbour_spacing_rmse_m"][0] + (1 - s["coverage_fraction"][0]) * 100.0)
    assert infos["glider_0"]["team_score_m"] == pytest.approx(team)
    errors = np.hypot(*(pos - env.params.target_m).T)
    last = int(np.argmax(env.engine_state.vehicles.landing_time_s[0]))  # it lands in the last step
    assert rewards["glider_0"] == pytest.approx(-team)
    assert rewards[f"glider_{last}"] == pytest.approx(-team - errors[last])
    b = BatchedFleetEnv(None, 2, SHALLOW, task="array")  # the batched env and the SB3 slots end at the row's end
    b.reset(seed=2)
    while not b.done:
        _, rew, _, _, info = b.step(np.zeros((2, 8, 2)))
    assert info["team_score_m"][0] == pytest.approx(team) and info["finished"].all()


def test_close_drops_collide_and_neighbours_are_observed():
    env = glider_fleet_v0.parallel_env(task="close_drops", overrides={"ocean.depth_m": 300.0})
    assert env.scenario.deployment.drop_interval_s == 5.0 and env.scenario.collisions.enabled
    assert env.observation_space("glider_0").shape == (OBS_DIM + 6,)
    obs, _ = env.reset(seed=1)
    contacts, penalised = 0, False
    while env.agents:
        obs, rew, term, _, infos = env.step({a: np.zeros(2) for a in env.agents})
        for a, info in infos.items():
            contacts += info.get("contacts", 0)
            penalised |= "contacts" in info and not term[a] and rew[a] <= -10.0
    assert contacts > 0 and penalised  # released 5 s apart over one point, they touch on the way down


def test_lossy_channel_ship_agent_and_its_batch_agree():
    env = glider_fleet_v0.parallel_env(task="lossy_channel", overrides={"navigation.max_range_m": 1500.0})
    assert env.possible_agents[-1] == "ship" and env.ship_reward == "fix_age"
    batch = ShipBatch(None, 2, {"navigation.max_range_m": 1500.0})
    obs = batch.reset(seed=7)
    pilots = [StalestShip(), StalestShip()]
    while not batch.all_done:
        raw = obs * batch.scale
        obs, rew, done, infos = batch.step([p(o) for p, o in zip(pilots, raw, strict=True)])
        assert np.all(rew <= 0)
    age, err = infos["mean_fix_age_s"], infos["landing_error_m"]
    assert np.all(np.isfinite(age)) and np.all(age > 0) and np.all(err < 10.0)
    assert batch.core.state.channel.vehicle["lost"].sum() > 0  # replies are lost on this channel
    with pytest.raises(ValueError, match="vehicle indices"):
        batch.step([8, 0])


def test_sb3_slots_of_the_array_task_end_together():
    venv = SB3VecEnv(None, 1, SHALLOW, task="array", normalize_obs=True)
    venv.seed(2)
    venv.reset()
    while True:
        _, rew, dones, infos = venv.step(np.zeros((8, 2), np.float32))
        if dones.any():
            break
    assert dones.all() and not any(i.get("idle") for i in infos)
    assert all(i["episode"]["r"] < 0 for i in infos)
