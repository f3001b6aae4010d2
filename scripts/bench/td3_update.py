#!/usr/bin/python3
"""Reference TD3 update in Python (Debian python3-torch), for `caerl bench update`.

The update is the one of the reference implementation (sfujim/TD3, TD3.py at HEAD, as described in
../shared/reference/BASELINES.md section 1): 256-256 ReLU MLPs, Adam 3e-4, twin critics, clipped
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

    actor = Actor(od, ad, a.hidden)
    actor_target = copy.deepcopy(actor)
    actor_opt = torch.optim.Adam(actor.parameters(), lr=3e-4)
    critic = Critic(od, ad, a.hidden)
    critic_target = copy.deepcopy(critic)
    critic_opt = torch.optim.Adam(critic.parameters(), lr=3e-4)
    it = 0

    def update():
        nonlocal it
        it += 1
        ind = rng.integers(0, n, size=a.batch)
        s, ac = torch.FloatTensor(state[ind]), torch.FloatTensor(action[ind])
        s2, r, nd = torch.FloatTensor(next_state[ind]), torch.FloatTensor(reward[ind]), torch.FloatTensor(not_done[ind])
        with torch.no_grad():
            noise = (torch.randn_like(ac) * 0.2).clamp(-0.5, 0.5)
            a2 = (actor_target(s2) + noise).clamp(-1.0, 1.0)
            tq1, tq2 = critic_target(s2, a2)
            y = r + nd * 0.99 * torch.min(tq1, tq2)
        q1, q2 = critic(s, ac)
        critic_loss = F.mse_loss(q1, y) + F.mse_loss(q2, y)
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()
        if it % 2 == 0:
            actor_loss = -critic.q1(s, actor(s)).mean()
            actor_opt.zero_grad()
            actor_loss.backward()
            actor_opt.step()
            for p_, tp in zip(critic.parameters(), critic_target.parameters()):
                tp.data.copy_(0.005 * p_.data + 0.995 * tp.data)
            for p_, tp in zip(actor.parameters(), actor_target.parameters()):
                tp.data.copy_(0.005 * p_.data + 0.995 * tp.data)

    report_rate("td3", update, a.updates, a.rounds, warmup=20, digits=1)


if __name__ == "__main__":
    main()
