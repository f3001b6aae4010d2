"""What the Python reference updates share: warm-up, timed rounds, the one output line that
`caerl bench update` parses (`python <name>: <X> updates/s ...`)."""
import statistics
import time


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
