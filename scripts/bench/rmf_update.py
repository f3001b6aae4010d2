#!/usr/bin/python3
"""Reference RMF update in Python (Debian python3-torch), for `caerl bench update --algo rmf`.

A re-implementation, written for this benchmark, of the update of pomdp-baselines' "separate"
recurrent TD3 (twni2016/pomdp-baselines at 28cb5dd: policies/models/policy_rnn.py,
recurrent_actor.py, recurrent_critic.py, torchkit/networks.py; as described in
docs/algorithms/rmf.md). No code is copied; the computation is the same:

- actor and critic each own embedders (Linear + ReLU: action 16, reward 16, observation 32), a
  one-layer nn.GRU (hidden 128, orthogonal weights, zero biases) and a current-input shortcut;
  the critic's GRU feeds two Q heads; heads are 256-256 MLPs (rlkit init);
- a batch of B subsequences of T steps, time-major, is extended to T + 1 steps (first
  observation + all next observations; zero previous action / reward / done prepended);
- every network runs over all T + 1 steps; the critic target uses positions 1..T, the losses are
  masked sums over valid steps divided by their number; the actor loss is -min(Q1, Q2) with the
  just-updated critic; no policy delay; Polyak 0.005 over parameters in a Python loop;
- sampling: B random start steps from a flat numpy buffer of random transitions with episode
  boundaries, gathered with fancy indexing, masks zero after an episode's end.

Prints one line: `python rmf: <updates/s> updates/s (median of R rounds of K updates)`.
"""
import copy

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from bench_common import bench_parser, report_rate, seeded


def embedder(n_in, n_out):
    # a size of 0 removes the input (pomdp-baselines' FeatureExtractor returns an empty tensor)
    return nn.Linear(n_in, n_out) if n_out > 0 else None


def embed(layer, x):
    return F.relu(layer(x)) if layer is not None else x.new_zeros(x.shape[:-1] + (0,))


class Head(nn.Module):
    """rlkit Mlp: hidden weights U(+-1/sqrt(weight.size(0))), bias 0.1; last layer U(+-init_w)."""

    def __init__(self, n_in, hidden, n_out, init_w):
        super().__init__()
        sizes = [n_in] + list(hidden)
        self.hidden = nn.ModuleList(nn.Linear(a, b) for a, b in zip(sizes[:-1], sizes[1:]))
        for fc in self.hidden:
            bound = 1.0 / np.sqrt(fc.weight.size(0))
            fc.weight.data.uniform_(-bound, bound)
            fc.bias.data.fill_(0.1)
        self.last = nn.Linear(sizes[-1], n_out)
        self.last.weight.data.uniform_(-init_w, init_w)
        self.last.bias.data.uniform_(-init_w, init_w)

    def forward(self, x):
        for fc in self.hidden:
            x = F.relu(fc(x))
        return self.last(x)


class Memory(nn.Module):
    """Embedders + GRU over (a_{t-1}, r_{t-1}, o_t), zero initial state, time-major."""

    def __init__(self, obs_dim, act_dim, a_emb, r_emb, o_emb, hidden):
        super().__init__()
        self.a = embedder(act_dim, a_emb)
        self.r = embedder(1, r_emb)
        self.o = embedder(obs_dim, o_emb)
        self.rnn = nn.GRU(a_emb + r_emb + o_emb, hidden)
        for name, p in self.rnn.named_parameters():
            if "bias" in name:
                nn.init.constant_(p, 0.0)
            else:
                nn.init.orthogonal_(p)

    def forward(self, prev_act, rew, obs):
        x = torch.cat((embed(self.a, prev_act), embed(self.r, rew), embed(self.o, obs)), dim=-1)
        out, _ = self.rnn(x)
        return out


class Actor(nn.Module):
    def __init__(self, obs_dim, act_dim, a_emb, r_emb, o_emb, hidden, layers):
        super().__init__()
        self.memory = Memory(obs_dim, act_dim, a_emb, r_emb, o_emb, hidden)
        self.shortcut = nn.Linear(obs_dim, o_emb)
        self.policy = Head(hidden + o_emb, layers, act_dim, 1e-3)

    def forward(self, prev_act, rew, obs):
        h = self.memory(prev_act, rew, obs)
        return torch.tanh(self.policy(torch.cat((h, F.relu(self.shortcut(obs))), dim=-1)))


class Critic(nn.Module):
    def __init__(self, obs_dim, act_dim, a_emb, r_emb, o_emb, hidden, layers):
        super().__init__()
        self.memory = Memory(obs_dim, act_dim, a_emb, r_emb, o_emb, hidden)
        width = a_emb + r_emb + o_emb
        self.shortcut = nn.Linear(obs_dim + act_dim, width)
        self.q1 = Head(hidden + width, layers, 1, 3e-3)
        self.q2 = Head(hidden + width, layers, 1, 3e-3)

    def forward(self, prev_act, rew, obs, cur_act):
        h = self.memory(prev_act, rew, obs)  # (T+1, B, H)
        if cur_act.shape[0] != obs.shape[0]:  # actions for the first T positions only
            h, obs = h[:-1], obs[:-1]
        x = torch.cat((h, F.relu(self.shortcut(torch.cat((obs, cur_act), dim=-1)))), dim=-1)
        return self.q1(x), self.q2(x)


def soft_update(target, source, tau):
    for tp, p in zip(target.parameters(), source.parameters()):
        tp.data.copy_(tp.data * (1.0 - tau) + p.data * tau)


def main():
    p = bench_parser(batch=64, updates=5, rounds=3)
    p.add_argument("--seq-len", type=int, default=64)
    p.add_argument("--hidden", type=int, default=128)
    p.add_argument("--warmup", type=int, default=20)  # as the C++ side (and bench_common)
    a = p.parse_args()
    rng = seeded(a)
    od, ad, T, B = a.obs_dim, a.act_dim, a.seq_len, a.batch
    gamma, tau, noise_std, noise_clip = 0.99, 0.005, 0.2, 0.5

    # flat buffer of random transitions; episodes of random lengths 10..1000
    n = a.buffer
    obs = rng.standard_normal((n + 1, od)).astype(np.float32)
    act = rng.uniform(-1, 1, (n, ad)).astype(np.float32)
    rew = rng.standard_normal((n, 1)).astype(np.float32)
    term = np.zeros((n, 1), dtype=np.float32)
    ep_end = np.zeros(n, dtype=bool)
    t = 0
    while t < n:
        t += int(rng.integers(10, 1000))
        if t <= n:
            ep_end[t - 1] = True
            term[t - 1] = float(rng.random() < 0.5)
    ep_end[-1] = True

    dims = (od, ad, 16, 16, 32, a.hidden, (256, 256))
    actor, critic = Actor(*dims), Critic(*dims)
    actor_target, critic_target = copy.deepcopy(actor), copy.deepcopy(critic)
    actor_opt = torch.optim.Adam(actor.parameters(), lr=3e-4)
    critic_opt = torch.optim.Adam(critic.parameters(), lr=3e-4)

    def sample():
        start = rng.integers(0, n - T, size=B)
        idx = start[None, :] + np.arange(T)[:, None]  # (T, B)
        ended = np.cumsum(ep_end[idx], axis=0) - ep_end[idx]  # episode ends before this step
        mask = (ended == 0).astype(np.float32)[..., None]
        f = torch.from_numpy
        return (f(obs[idx]), f(act[idx]), f(rew[idx]), f(term[idx]), f(obs[idx + 1]), f(mask))

    def update():
        o, ac, r, d, o2, m = sample()
        zeros = lambda k: torch.zeros((1, B, k))
        observs = torch.cat((o[[0]], o2), dim=0)  # (T+1, B, od)
        actions = torch.cat((zeros(ad), ac), dim=0)
        rewards = torch.cat((zeros(1), r), dim=0)
        dones = torch.cat((zeros(1), d), dim=0)
        num_valid = torch.clamp(m.sum(), min=1.0)
        with torch.no_grad():
            new_a = actor_target(actions, rewards, observs)
            new_a = (new_a + (torch.randn_like(new_a) * noise_std).clamp(-noise_clip, noise_clip)).clamp(-1, 1)
            tq1, tq2 = critic_target(actions, rewards, observs, new_a)
            y = (rewards + (1.0 - dones) * gamma * torch.min(tq1, tq2))[1:]
        q1, q2 = critic(actions, rewards, observs, actions[1:])
        q1, q2, y = q1 * m, q2 * m, y * m
        critic_loss = ((q1 - y) ** 2).sum() / num_valid + ((q2 - y) ** 2).sum() / num_valid
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()
        pa = actor(actions, rewards, observs)
        p1, p2 = critic(actions, rewards, observs, pa)
        actor_loss = ((-torch.min(p1, p2))[:-1] * m).sum() / num_valid
        actor_opt.zero_grad()
        actor_loss.backward()
        actor_opt.step()
        soft_update(critic_target, critic, tau)
        soft_update(actor_target, actor, tau)

    report_rate("rmf", update, a.updates, a.rounds, warmup=a.warmup, digits=2)


if __name__ == "__main__":
    main()
