"""What splitting faces where a surface hangs just off them costs (docs/ALGORITHM.md §9b): each
scene solved as the add-on's default bakes it (patches, links, the ambient term) and with
--whole-faces, at one tolerance, the two alternating so both see the same machine load:

/usr/bin/python3 bench/gap_split.py --build B --out OUT --tolerance 0.03 [--repeats 3] \
    --case cornell=cornell.animrad --case door5k=door5k.animrad ...

Reports faces and receivers solved, shots, rays, the shot loop's time (the median run) and peak
memory, and the time ratio. What the split buys is measured against Cycles and finer faces
(docs/ACCURACY.md cases 12, 20 and 27), not here. Writes OUT/gap_split.json and OUT/gap_split.png.
"""
import os

import benchlib

KINDS = (("split", False), ("whole", True))


def main():
    parser = benchlib.case_parser(__doc__.splitlines()[0])
    parser.add_argument("--tolerance", type=float, default=0.03)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rows = {}
    for name, scene in benchlib.cases(args):
        runs = {kind: [] for kind, _ in KINDS}
        for _ in range(args.repeats):
            for kind, whole in KINDS:
                runs[kind].append(benchlib.run_animrad(args.build, scene, tolerance=args.tolerance, patch_faces=0,
                                                       ambient=True, whole_faces=whole))
        rows[name] = {kind: benchlib.median_of(kind_runs) for kind, kind_runs in runs.items()}
    benchlib.save_json(args.out, "gap_split", {"tolerance": args.tolerance, "cases": rows})
    print("| scene | faces solved: split / whole | receivers | shots | rays | shot loop | peak | time ratio |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, row in rows.items():
        s, w = row["split"], row["whole"]
        print("| %s | %d / %d | %d / %d | %d / %d | %.3g / %.3g | %.2f s / %.2f s | %d / %d MiB | %.2f |" % (
            name, s["faces"], w["faces"], s["receivers"], w["receivers"], s["shots"], w["shots"], s["rays"], w["rays"],
            s["seconds_shots"], w["seconds_shots"], s["peak_mib"], w["peak_mib"], s["seconds_shots"] / w["seconds_shots"]))
    plot(args, rows)


def plot(args, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = list(rows)
    figure, axis = plt.subplots(figsize=(6, 3.5))
    for offset, (kind, label) in ((-0.2, ("split", "faces split (default)")), (0.2, ("whole", "--whole-faces"))):
        axis.bar([k + offset for k in range(len(names))], [rows[n][kind]["seconds_shots"] for n in names], 0.4,
                 label=label)
    axis.set_xticks(range(len(names)), names)
    axis.set_ylabel("shot loop (s), 2 threads")
    axis.set_title("Faces split where a surface hangs off them: cost (tolerance %g)" % args.tolerance)
    axis.legend()
    figure.tight_layout()
    figure.savefig(os.path.join(args.out, "gap_split.png"), dpi=100)


if __name__ == "__main__":
    main()
