"""What the Python reference updates share: the common command line, seeding, warm-up, timed
rounds, the one output line that `caerl bench update` parses (`python <name>: <X> updates/s ...`)."""
import argparse
import statistics
import time


def bench_parser(batch, updates=200, rounds=5):
    """The options every reference update takes (`caerl bench update` passes them); a script adds
    its own."""
    p = argparse.ArgumentParser()
    p.add_argument("--obs-dim", type=int, required=True, help="one step's observation size D")
    p.add_argument("--act-dim", type=int, required=True)
    p.add_argument("--batch", type=int, default=batch)
    p.add_argument("--updates", type=int, default=updates)
    p.add_argument("--rounds", type=int, default=rounds)
    p.add_argument("--buffer", type=int, default=20000, help="transitions of synthetic replay data")
    p.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    return p


def seeded(args):
    """Sets torch's thread count and seed; -> the numpy generator of the synthetic data."""
    import numpy as np
    import torch
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    return np.random.default_rng(0)


def report_rate(name, update, updates, rounds, warmup=20, digits=1):
    """Runs `update` `warmup` times, then `rounds` rounds of `updates` calls; prints the median
    rate in the format `caerl bench update` reads."""
    for _ in range(warmup):
        update()
    rates = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(updates):
            update()
        rates.append(updates / (time.perf_counter() - t0))
    print(f"python {name}: {statistics.median(rates):.{digits}f} updates/s "
          f"(median of {rounds} rounds of {updates} updates)")
