"""A sweep's pictures and page: the plot (heatmap.png or plot.png) and index.html."""

import base64
import io
import math
import os

from handsim._sweep_point import FAILED
from handsim.screwing_report import write_atomically


# ---- The plot ----

def plot(out, spec, rows):
    """heatmap.png for two swept keys, plot.png for one; nothing for more."""
    keys, value = spec["keys"], spec["plot"]["value"]
    if len(keys) not in (1, 2) or not rows:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def number(r, k):
        try:
            return float(r[k])
        except (KeyError, TypeError, ValueError):
            return math.nan

    def val(r):
        v = r.get(value, "")
        if v in ("True", "False"):
            return 1.0 if v == "True" else 0.0
        return number(r, value)

    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=100)
    name = os.path.basename(spec["scenario"])
    if len(keys) == 1:
        pts = sorted((number(r, keys[0]), val(r)) for r in rows)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-")
        ax.set_xlabel(keys[0])
        ax.set_ylabel(value)
        target = "plot.png"
    else:
        xs = sorted({number(r, keys[0]) for r in rows})
        ys = sorted({number(r, keys[1]) for r in rows})
        grid = len(xs) * len(ys) == len(rows)
        if grid:
            import numpy as np
            z = np.full((len(ys), len(xs)), np.nan)
            for r in rows:
                z[ys.index(number(r, keys[1])), xs.index(number(r, keys[0]))] = val(r)
            binary = value == "ok"
            im = ax.pcolormesh(_edges(xs), _edges(ys), z, shading="flat",
                               cmap="RdYlGn" if binary else "viridis",
                               vmin=0 if binary else None, vmax=1 if binary else None)
            if binary and len(xs) <= 15 and len(ys) <= 15:
                for r in rows:  # why a point fails, in its cell
                    why = _why(r)
                    if why:
                        ax.text(number(r, keys[0]), number(r, keys[1]), why, ha="center",
                                va="center", fontsize=7)
        else:
            im = ax.scatter([number(r, keys[0]) for r in rows], [number(r, keys[1]) for r in rows],
                            c=[val(r) for r in rows], cmap="viridis")
        cb = fig.colorbar(im, ax=ax)
        cb.set_label("met (1) or not (0); a failing cell says why" if value == "ok" else value)
        ax.set_xlabel(keys[0])
        ax.set_ylabel(keys[1])
        target = "heatmap.png"
    what = "every criterion met" if value == "ok" else value
    ax.set_title(f"{name}: {what}, {len(rows)} points")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    write_atomically(os.path.join(out, target), buf.getvalue())
    return target


# Short names of the criteria, for a failing cell of the heatmap.
_SHORT = {"tracking": "track", "no_slip": "slip", "force_tracking": "force", "solver": "solver",
          "forces": "forces"}


def _why(row):
    """'' for a point that meets every criterion, else its status or failed criteria."""
    if str(row.get("ok")) == "True":
        return ""
    if row["status"] != "completed":
        return {"grasp_lost": "lost"}.get(row["status"], row["status"])
    return "\n".join(v for k, v in _SHORT.items() if str(row.get(k + ".ok")) == "False")


def _edges(v):
    """Cell edges around sorted centres, for pcolormesh."""
    if len(v) == 1:
        return [v[0] - 0.5, v[0] + 0.5]
    mids = [(a + b) / 2 for a, b in zip(v, v[1:])]
    return [2 * v[0] - mids[0]] + mids + [2 * v[-1] - mids[-1]]


# ---- The index page ----

_SORT_SCRIPT = """
for (const th of document.querySelectorAll("th")) th.addEventListener("click", () => {
  const table = th.closest("table"), body = table.tBodies[0], k = th.cellIndex;
  const up = th.dataset.order !== "up";
  for (const other of table.querySelectorAll("th")) delete other.dataset.order;
  th.dataset.order = up ? "up" : "down";
  const key = (row) => {
    const text = row.cells[k].textContent, x = parseFloat(text);
    return isNaN(x) ? text : x;
  };
  const rows = [...body.rows].sort((a, b) => {
    const x = key(a), y = key(b);
    const c = typeof x === typeof y ? (x < y ? -1 : x > y ? 1 : 0) : typeof x === "number" ? -1 : 1;
    return up ? c : -c;
  });
  for (const r of rows) body.appendChild(r);
});
"""


def write_index(out, spec, rows, figure):
    """DIR/index.html: one page that opens with no network: the plot, and a row per
    point (its keys, status, what failed, message) linking its report; a click on a
    column's head sorts by it."""
    from html import escape
    keys = spec["keys"]
    ok = sum(1 for r in rows if str(r.get("ok")) == "True")
    failed = sum(1 for r in rows if r["status"] == FAILED)
    parts = [
        "<!DOCTYPE html>\n<html lang='en'>\n<head>\n<meta charset='utf-8'>\n<title>",
        escape(f"sweep of {os.path.basename(spec['scenario'])}"), "</title>\n<style>\n"
        "body { font: 14px/1.4 system-ui, sans-serif; margin: 24px; color: #222; }\n"
        "table { border-collapse: collapse; } td, th { padding: 2px 8px; text-align: left; }\n"
        "th { cursor: pointer; border-bottom: 1px solid #999; user-select: none; }\n"
        "th[data-order=up]::after { content: ' \\25b2'; } "
        "th[data-order=down]::after { content: ' \\25bc'; }\n"
        "tr:nth-child(even) td { background: #f4f4f6; } .pass { color: #11803a; } "
        ".fail { color: #c0262d; } img { max-width: 100%; }\n</style>\n</head>\n<body>\n",
        f"<h1>{escape(os.path.basename(spec['scenario']))}: {len(rows)} points</h1>\n",
        f"<p>{ok} meet every criterion, {failed} failed to run. Keys: "
        f"{escape(', '.join(keys))}. The table as CSV: <a href='results.csv'>results.csv</a>."
        "</p>\n"]
    if figure:
        with open(os.path.join(out, figure), "rb") as f:
            data = base64.b64encode(f.read()).decode()
        parts.append(f"<img alt='{escape(figure)}' src='data:image/png;base64,{data}'>\n")
    parts.append("<table>\n<thead><tr><th>point</th>" +
                 "".join(f"<th>{escape(k)}</th>" for k in keys) +
                 "<th>status</th><th>criteria</th><th>why</th><th>message</th></tr></thead>\n"
                 "<tbody>\n")
    for r in rows:
        point = f"{int(r['point']):04d}"
        link = (f"<a href='{escape(r['dir'])}/report.html'>{point}</a>"
                if r.get("dir") else point)
        met = str(r.get("ok")) == "True"
        parts.append(
            f"<tr><td>{link}</td>" + "".join(f"<td>{escape(str(r.get(k, '')))}</td>" for k in keys) +
            f"<td>{escape(r['status'])}</td><td class='{'pass' if met else 'fail'}'>"
            f"{'met' if met else 'not met'}</td><td>{escape(_why(r).replace(chr(10), ', '))}</td>"
            f"<td>{escape(str(r.get('message', '')))}</td></tr>\n")
    parts.append(f"</tbody>\n</table>\n<script>{_SORT_SCRIPT}</script>\n</body>\n</html>\n")
    write_atomically(os.path.join(out, "index.html"), "".join(parts))
