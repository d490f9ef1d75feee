"""Blunt Fin from Python: render Table 1 (a), plot the image and the
iterations of the peeling loop, and compare with the paper's count.

Run it as it is, from anywhere (docs/python.md says how to install):

    pip install ./python matplotlib
    python docs/python-example.py

It writes bluntfin-python.png into the current folder and prints the
frame's statistics beside the paper's Table 1 (a). The first run downloads
Blunt Fin (1.3 MB) into the user cache, as `curvipeel render` does.
"""

import os

import matplotlib

if not os.environ.get("DISPLAY"):
    matplotlib.use("Agg")  # no screen: write the figure only
import matplotlib.pyplot as plt

import curvipeel

# Table 1 (a): Blunt Fin, with the row's camera, transfer function and
# sample distance: for a Table 1 dataset they are what render picks when
# none is given (`curvipeel render --dataset bluntfin`; the row's files, as
# `render --camera/--tf` reads them, are in curvipeel.views.row("a")).
grid = curvipeel.datasets.load("bluntfin")
frame = curvipeel.render(grid, size=256)
print(frame.summary)

# The same frame iteration by iteration (Figure 6 rows 10-19): how many rays
# are still marching and how many cells each iteration draws.
trace = curvipeel.trace(grid, size=256)
steps = trace.records[1:]  # records[0] is the entry (rows 1-9)
iterations = [r["iteration"] for r in steps]

paper = {r["view"]: r for r in curvipeel.published.table1()}["a"]
print(
    f"iterations: {frame.iterations} here, {paper['iterations']} in the paper's Table 1 (a)"
    f" ({'the same' if frame.iterations == paper['iterations'] else 'different'}); "
    f"the trace counts {trace.iterations}"
)

fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.6))
left.imshow(frame.image[..., :3])  # RGB over black, as the PNG
left.set_title(f"Blunt Fin, Table 1 (a), {frame.image.shape[1]}×{frame.image.shape[0]}")
left.axis("off")
right.plot(iterations, [r["rays_before"] for r in steps], label="rays still marching")
right.plot(iterations, [r["active_cells"] for r in steps], label="active cells drawn")
right.axvline(paper["iterations"], color="grey", linestyle="--",
              label=f"paper: {paper['iterations']} iterations")
right.set_xlabel("iteration of the peeling loop")
right.set_ylabel("count (log scale)")
right.set_yscale("log")
right.set_title(f"{frame.iterations} iterations, {frame.rendered_cells} rendered cells")
right.legend()
fig.tight_layout()
fig.savefig("bluntfin-python.png", dpi=100)
print("figure           bluntfin-python.png")
