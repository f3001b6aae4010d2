#!/usr/bin/python3
"""Reference TD3 update in Python (Debian python3-torch), for `caerl bench update`.

The update is the one of the reference implementation (sfujim/TD3, TD3.py at HEAD, as described in
docs/algorithms/td3.md): 256-256 ReLU MLPs, Adam 3e-4, twin critics, clipped
target noise 0.2/0.5, policy delay 2, Polyak 0.005 through a Python loop over parameters, uniform
sampling from a numpy replay buffer of float32 arrays. Written for this benchmark; no code copied.
Prints one line: `python td3: <updates/s> updates/s (median of R rounds of K updates)`.
"""
import copy

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from bench_common import bench_parser, report_rate, seeded


class Actor(nn.Module):
    def __init__(self, obs_dim, act_dim, hidden):
        super().__init__()
        self.l1 = nn.Linear(obs_dim, hidden)
        self.l2 = nn.Linear(hidden, hidden)
        self.l3 = nn.Linear(hidden, act_dim)

    def forward(self, s):
        a = F.relu(self.l1(s))
        a = F.relu(self.l2(a))
        return torch.tanh(self.l3(a))


class Critic(nn.Module):
    def __init__(self, obs_dim, act_dim, hidden):
        super().__init__()
        self.l1 = nn.Linear(obs_dim + act_dim, hidden)
        self.l2 = nn.Linear(hidden, hidden)
        self.l3 = nn.Linear(hidden, 1)
        self.l4 = nn.Linear(obs_dim + act_dim, hidden)
        self.l5 = nn.Linear(hidden, hidden)
        self.l6 = nn.Linear(hidden, 1)

    def forward(self, s, a):
        sa = torch.cat([s, a], 1)
        q1 = self.l3(F.relu(self.l2(F.relu(self.l1(sa)))))
        q2 = self.l6(F.relu(self.l5(F.relu(self.l4(sa)))))
        return q1, q2

    def q1(self, s, a):
        sa = torch.cat([s, a], 1)
        return self.l3(F.relu(self.l2(F.relu(self.l1(sa)))))


class TD3:
    """The reference algorithm's networks, optimisers and one update (TD3.py's train()); also used
    by scripts/crosscheck/td3_on_caerl_env.py, which trains it on caerl's C++ environments."""

    def __init__(self, obs_dim, act_dim, hidden=256):
        self.actor = Actor(obs_dim, act_dim, hidden)
        self.actor_target = copy.deepcopy(self.actor)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=3e-4)
        self.critic = Critic(obs_dim, act_dim, hidden)
        self.critic_target = copy.deepcopy(self.critic)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=3e-4)
        self.it = 0

    def update(self, s, ac, s2, r, nd):
        """One update on a batch of [B, .] float32 tensors (nd: 1 - terminated)."""
        self.it += 1
        with torch.no_grad():
            noise = (torch.randn_like(ac) * 0.2).clamp(-0.5, 0.5)
            a2 = (self.actor_target(s2) + noise).clamp(-1.0, 1.0)
            tq1, tq2 = self.critic_target(s2, a2)
            y = r + nd * 0.99 * torch.min(tq1, tq2)
        q1, q2 = self.critic(s, ac)
        critic_loss = F.mse_loss(q1, y) + F.mse_loss(q2, y)
        self.critic_opt.zero_grad()
        critic_loss.backward()
        self.critic_opt.step()
        if self.it % 2 == 0:
            actor_loss = -self.critic.q1(s, self.actor(s)).mean()
            self.actor_opt.zero_grad()
            actor_loss.backward()
            self.actor_opt.step()
            for p_, tp in zip(self.critic.parameters(), self.critic_target.parameters()):
                tp.data.copy_(0.005 * p_.data + 0.995 * tp.data)
            for p_, tp in zip(self.actor.parameters(), self.actor_target.parameters()):
                tp.data.copy_(0.005 * p_.data + 0.995 * tp.data)


def main():
    p = bench_parser(batch=256)
    p.add_argument("--hidden", type=int, default=256)
    a = p.parse_args()
    rng = seeded(a)

    n, od, ad = a.buffer, a.obs_dim, a.act_dim
    state = rng.standard_normal((n, od)).astype(np.float32)
    action = rng.uniform(-1, 1, (n, ad)).astype(np.float32)
    next_state = rng.standard_normal((n, od)).astype(np.float32)
    reward = rng.standard_normal((n, 1)).astype(np.float32)
    not_done = np.ones((n, 1), dtype=np.float32)
    td3 = TD3(od, ad, a.hidden)

    def update():
        ind = rng.integers(0, n, size=a.batch)
        td3.update(torch.FloatTensor(state[ind]), torch.FloatTensor(action[ind]),
                   torch.FloatTensor(next_state[ind]), torch.FloatTensor(reward[ind]),
                   torch.FloatTensor(not_done[ind]))

    report_rate("td3", update, a.updates, a.rounds, warmup=20, digits=1)


if __name__ == "__main__":
    main()
