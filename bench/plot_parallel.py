"""Chart of bench_parallel's CSV: throughput of each kernel as a serial loop and as parallel_for
at 1 and 2 threads, against the measured bandwidth (the serial triad). Writes CSV.png."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

path = sys.argv[1]
rows = list(csv.DictReader(open(path)))
kernels = sorted({r["kernel"] for r in rows}, key=lambda k: [r["kernel"] for r in rows].index(k))
fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
width = 0.25
labels = ["serial_loop/1", "parallel_for/1", "parallel_for/2"]
for n, lab in enumerate(labels):
    variant, threads = lab.split("/")
    vals = []
    for k in kernels:
        match = [r for r in rows if r["kernel"] == k and r["variant"] == variant and r["threads"] == threads]
        vals.append(float(match[0]["GB_per_s"]) if match else 0.0)
    bars = ax.bar([i + (n - 1) * width for i in range(len(kernels))], vals, width, label=lab.replace("/", ", threads "))
    ax.bar_label(bars, fmt="%.1f", fontsize=8)
ax.set_xticks(range(len(kernels)), kernels)
ax.set_ylabel("effective bandwidth [GB/s]")
r0 = rows[0]
ax.set_title(f"parallel_for vs serial loop\n{r0['cpu']}, {r0['compiler']}, oneTBB {r0['tbb']}", fontsize=9)
ax.legend(fontsize=8)
png = path[:-4] + ".png" if path.endswith(".csv") else path + ".png"
fig.savefig(png, dpi=110)
print(f"wrote {png}")
