"""The benchmark's picture: throughput against N, one panel per op, the copy limit as
the roofline."""

from __future__ import annotations

import math
from pathlib import Path


def draw_png(rows: list[dict], order: list[str], path: Path, subtitle: str) -> str | None:
    """The picture of :func:`figure` written to `path`. Returns a note when it cannot draw."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return "matplotlib is not installed: no PNG drawn (pip install matplotlib)"
    drawn = figure(rows, order, subtitle)
    if drawn is None:
        return None
    path.parent.mkdir(parents=True, exist_ok=True)
    drawn.savefig(path, dpi=100)
    plt.close(drawn)
    return None


def figure(rows: list[dict], order: list[str], subtitle: str):
    """Throughput against N, log-log, one panel per op (in `order`), the copy limit as
    the roofline: a matplotlib Figure, or None when no row is of an op in `order`."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.ticker import NullLocator

    ops = [name for name in order if any(r["op"] == name for r in rows)]
    if not ops:
        return None
    colours = {"quatkit": "C0", "numpy": "C1", "scipy": "C2", "numpy-quaternion": "C3", "copy": "black"}
    labels = {"quatkit": "quatkit (out=)", "numpy": "NumPy baseline", "scipy": "SciPy",
              "numpy-quaternion": "numpy-quaternion", "copy": "copy limit (roofline)"}
    styles = {"float64": "-", "float32": "--"}
    columns = min(4, len(ops))
    rows_of_panels = math.ceil(len(ops) / columns)
    drawing, axes = plt.subplots(rows_of_panels, columns, squeeze=False, figsize=(4 * columns, 3 * rows_of_panels + 1.6))
    for ax, op in zip(axes.flat, ops):
        for dtype, style in styles.items():
            mine = sorted((r for r in rows if r["op"] == op and r["dtype"] == dtype), key=lambda r: r["n"])
            for name, colour in colours.items():
                points = [(r["n"], r["n"] / r["seconds"][name]) for r in mine if name in r["seconds"]]
                if points:
                    ax.plot(*zip(*points, strict=True), style, color=colour, linewidth=1 if name == "copy" else 1.5,
                            marker=None if name == "copy" else ".")
        ax.set_xscale("log")
        ax.set_yscale("log")
        # Decades only: minor ticks on two dozen log axes are slow to draw.
        ax.xaxis.set_minor_locator(NullLocator())
        ax.yaxis.set_minor_locator(NullLocator())
        ax.set_title(op, fontsize=10)
        ax.set_xlabel("N", fontsize=8)
        ax.set_ylabel("elements / s", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(ops):]:
        ax.axis("off")
    legend = [Line2D([], [], color=c, label=labels[name]) for name, c in colours.items()]
    legend += [Line2D([], [], color="grey", linestyle=s, label=d) for d, s in styles.items()]
    drawing.legend(handles=legend, loc="lower center", ncol=len(legend), fontsize=8, frameon=False)
    drawing.suptitle(f"quatkit throughput against N\n{subtitle}", fontsize=10)
    # Fixed margins in inches: tight_layout measures every tick label, which is slow.
    height = drawing.get_figheight()
    drawing.subplots_adjust(left=0.06, right=0.98, top=1 - 1.1 / height, bottom=0.7 / height, hspace=0.5, wspace=0.3)
    return drawing
