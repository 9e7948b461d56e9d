"""A solve shared by MPI processes (docs/ALGORITHM.md §13a): strong scaling as far as this machine
goes, and a model of where it stops on a cluster, from measured per-shot compute and traffic.

/usr/bin/python3 bench/mpi_scaling.py --build B --mpi B/animrad_cli_mpi --out OUT --name door \
    --scene door.animrad [--shots 30] [--repeats 3] [--counts 1,2,4,8,16] [--count-shots 4]

1. Timed, side by side (the configurations alternate in every repeat, so they see the same load):
   one process with one thread, two processes with one thread each, one process with two threads;
   --shots shots each, the median shot-loop time. The two-process results must equal the one's.
2. Counted (times ignored: the processes share 2 cores): for each process count P, the rays of a
   shot summed over the processes (receivers on the edge of two shares are traced by both), the
   most one process traced (the share that everyone waits for), and the first process's exchanges
   per shot (calls and bytes), from the difference of a --count-shots and a 2 x --count-shots solve.
3. The model: t(P) = a w(P) + s + calls (alpha ceil(log2 P)) + bytes / beta per shot, with w(P) the
   largest process's rays over one process's, a (the work that divides) and s (what every process
   repeats: the shooter's geometry, the chunk sums, the components) from the timed one- and
   two-process runs, and two networks' latency alpha and bandwidth beta.
Writes OUT/mpi_scaling_NAME.json and OUT/mpi_scaling_NAME.png.
"""
import filecmp
import json
import math
import os
import subprocess
import tempfile

import benchlib

NETWORKS = {"InfiniBand-class (2 us, 10 GB/s)": (2e-6, 10e9), "10 Gb Ethernet (30 us, 1 GB/s)": (30e-6, 1e9)}
# Open MPI refuses to start as root unless told that it is meant.
ENVIRONMENT = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def solve(args, processes, threads, shots, results=None, memory=False):
    """One solve by the MPI CLI (through mpirun for more than one process); its stats, with memory
    the largest peak resident memory of one process (MiB, from /usr/bin/time in each)."""
    with tempfile.TemporaryDirectory() as folder:
        stats_path = os.path.join(folder, "stats.json")
        command = [args.mpi, args.scene, "--quiet", "--stats", stats_path, "--threads", str(threads),
                   "--max-shots", str(shots)] + (["--results", results] if results else [])
        if memory:
            peak = os.path.join(folder, "peak")
            command = ["sh", "-c", '/usr/bin/time -f %%M -o "%s.${OMPI_COMM_WORLD_RANK:-0}" "$@"' % peak,
                       "sh"] + command
        # Open MPI binds up to two processes to a core each by default: a process's threads would
        # then share one core.
        command = [args.mpiexec, "--oversubscribe", "--bind-to", "none", "-np", str(processes)] + command
        subprocess.run(command, check=True, env=ENVIRONMENT, capture_output=True)
        stats = json.load(open(stats_path))
        if memory:
            stats["peak_mib"] = max(int(open(os.path.join(folder, name)).read().split()[-1])
                                    for name in os.listdir(folder) if name.startswith("peak.")) / 1024.0
    stats["seconds_shots"] = stats["seconds_total"] - stats["seconds_build"]
    stats.pop("history")
    return stats


def timed(args):
    configurations = {"1 process x 1 thread": (1, 1), "2 processes x 1 thread": (2, 1),
                      "1 process x 2 threads": (1, 2)}
    runs = {name: [] for name in configurations}
    outputs = {name: os.path.join(args.out, "mpi_%d_%d.bin" % pt) for name, pt in configurations.items()}
    for _ in range(args.repeats):
        for name, (processes, threads) in configurations.items():
            runs[name].append(solve(args, processes, threads, args.shots, outputs[name]))
    identical = all(filecmp.cmp(outputs["1 process x 1 thread"], path, shallow=False) for path in outputs.values())
    for path in outputs.values():
        os.remove(path)
    summary = {}
    for name, stats in runs.items():
        chosen = sorted(stats, key=lambda s: s["seconds_shots"])[len(stats) // 2]
        summary[name] = {"seconds_shots": chosen["seconds_shots"], "all": [s["seconds_shots"] for s in stats],
                         "seconds_exchange": chosen["seconds_exchange"], "rays": chosen["rays"],
                         "shots": chosen["shots"]}
        print("%-24s %7.2f s for %d shots (all: %s), exchanges %.3f s" % (
            name, chosen["seconds_shots"], chosen["shots"], ", ".join("%.2f" % s for s in summary[name]["all"]),
            chosen["seconds_exchange"]))
    return summary, identical


def counted(args):
    counts = {}
    for processes in [int(p) for p in args.counts.split(",")]:
        short, long = (solve(args, processes, 1, shots, memory=True)
                       for shots in (args.count_shots, 2 * args.count_shots))
        shots = long["shots"] - short["shots"]
        keys = ("rays", "largest_process_rays", "form_factors", "exchange_calls", "exchange_bytes")
        counts[processes] = {key: (long[key] - short[key]) / shots for key in keys}
        counts[processes]["peak_mib"] = long["peak_mib"]
        print("%3d processes: per shot %.4g rays (%.4g on the busiest), %.4g form factors, %.1f exchanges, "
              "%.4g bytes; %.0f MiB peak a process" % (processes, *(counts[processes][k] for k in keys),
                                                      long["peak_mib"]))
    for processes in counts:
        counts[processes]["work_ratio"] = counts[processes]["rays"] / counts[1]["rays"]
        counts[processes]["busiest_share"] = counts[processes]["largest_process_rays"] / counts[1]["rays"]
    return counts


def model(summary, counts):
    """a and s per shot from the timed one- and two-process runs; t(P) per network."""
    one, two = summary["1 process x 1 thread"], summary["2 processes x 1 thread"]
    t1, t2 = one["seconds_shots"] / one["shots"], two["seconds_shots"] / two["shots"]
    exchange2 = two["seconds_exchange"] / two["shots"]
    w2 = counts[2]["busiest_share"]
    # t1 = a + s, t2 = a w2 + s + exchange2
    a = (t1 - t2 + exchange2) / (1 - w2)
    s = t1 - a
    predicted = {}
    for network, (alpha, beta) in NETWORKS.items():
        predicted[network] = {}
        for processes, count in counts.items():
            steps = math.ceil(math.log2(processes)) if processes > 1 else 0
            t = (a * count["busiest_share"] + s + count["exchange_calls"] * alpha * steps +
                 count["exchange_bytes"] / beta)
            predicted[network][processes] = {"seconds_per_shot": t, "speedup": t1 / t}
    return {"a": a, "s": s, "t1": t1, "t2": t2, "exchange2": exchange2, "predicted": predicted}


def plot(args, summary, counts, fitted):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axes = plt.subplots(figsize=(6, 4))
    processes = sorted(counts)
    axes.plot(processes, processes, "k:", label="ideal")
    for network, values in fitted["predicted"].items():
        axes.plot(processes, [values[p]["speedup"] for p in processes], "o-", label="model: " + network)
    measured = fitted["t1"] / fitted["t2"]
    axes.plot([1, 2], [1, measured], "s", color="black", markersize=8, label="measured (this machine)")
    axes.set_xscale("log", base=2)
    axes.set_yscale("log", base=2)
    axes.set_xlabel("processes (one thread each)")
    axes.set_ylabel("speedup of the shot loop")
    axes.set_title("%s: a solve shared by MPI processes" % args.name)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(os.path.join(args.out, "mpi_scaling_%s.png" % args.name), dpi=100)


def main():
    parser = benchlib.scene_run_parser(__doc__.splitlines()[0])
    parser.add_argument("--mpi", required=True, help="the CLI's MPI build")
    parser.add_argument("--mpiexec", default="mpirun")
    parser.add_argument("--shots", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--counts", default="1,2,4,8,16")
    parser.add_argument("--count-shots", type=int, default=4)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    summary, identical = timed(args)
    print("results of 1 and 2 processes and of 2 threads bitwise identical: %s" % identical)
    counts = counted(args)
    fitted = model(summary, counts)
    print("per shot: a = %.3f s divides, s = %.3f s repeated by every process" % (fitted["a"], fitted["s"]))
    for network, values in fitted["predicted"].items():
        print("%s: %s" % (network, ", ".join("%d: %.1fx" % (p, v["speedup"]) for p, v in values.items())))
    benchlib.save_json(args.out, "mpi_scaling_" + args.name, {
        "scene": args.scene, "shots": args.shots, "timed": summary, "identical": identical,
        "counted": counts, "model": fitted})
    plot(args, summary, counts, fitted)


if __name__ == "__main__":
    main()
