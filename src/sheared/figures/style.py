"""The one figure style of the project, and writing figures with their provenance.

* :data:`STYLE` / :func:`use_style`: the matplotlib rc settings every figure is drawn with
  (serif text, inward ticks on all sides, small fonts for a two-column paper).
* :func:`phi_colour`, :data:`PHI_MARKERS`: a volume fraction keeps its colour and marker in
  every figure.
* :func:`mark_synthetic`: the synthetic-data label, drawn inside an axes.
* :func:`save_figure`: PDF (vector) and PNG written atomically, with metadata naming the rule,
  the config hash and the input files; :func:`read_figure_metadata` reads it back.

Metadata layout. PNG: text chunks ``Title``, ``Software``, ``rule``, ``config_sha256``,
``inputs`` (JSON list), ``options`` (JSON object), ``sheared_version``. PDF (only the
standard info keys are allowed):
``Title``, ``Author``, ``Creator`` (``sheared <version>, rule <rule>``), ``Subject``
(``config_sha256 <hash>``) and ``Keywords`` (the whole metadata as JSON).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import textwrap
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from sheared._version import full_version

#: The rc settings of every figure (one style for the whole paper).
STYLE: dict[str, Any] = {
    "font.family": "serif",
    "font.size": 8.5,
    "axes.labelsize": 8.5,
    "axes.titlesize": 8.5,
    "axes.linewidth": 0.7,
    "legend.fontsize": 7,
    "legend.frameon": False,
    "xtick.labelsize": 7.5,
    "ytick.labelsize": 7.5,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "lines.linewidth": 1.0,
    "lines.markersize": 4.5,
    "errorbar.capsize": 1.5,
    "mathtext.fontset": "dejavuserif",
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.03,
    "figure.dpi": 100,
    # Keep text as text in the PDF (Type 42 fonts embed; Type 3 would not be searchable).
    "pdf.fonttype": 42,
}

#: Marker of each volume fraction, by its rank in the figure (simulations).
PHI_MARKERS = ("o", "s", "^", "D", "v", "P")
#: Palette of the volume fractions, in increasing phi.
PHI_COLOURS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02")
#: Colours of the stress contributions (Fig. 3) in the run-file order.
CONTRIBUTION_COLOURS = {
    "stk": "#9ecae1",
    "lub": "#3182bd",
    "ctt": "#e6550d",
    "vdw": "#31a354",
    "total": "black",
}
#: Style of the synthetic-data label.
LABEL_STYLE = {"fontsize": 6.5, "color": "0.25", "style": "italic"}


def phi_colour(phi: float, all_phi: Sequence[float]) -> str:
    """The colour of ``phi`` among ``all_phi`` (sorted); stable across figures."""
    ranks = sorted({round(float(p), 6) for p in all_phi})
    return PHI_COLOURS[ranks.index(round(float(phi), 6)) % len(PHI_COLOURS)]


def phi_marker(phi: float, all_phi: Sequence[float]) -> str:
    """The marker of ``phi`` among ``all_phi`` (sorted)."""
    ranks = sorted({round(float(p), 6) for p in all_phi})
    return PHI_MARKERS[ranks.index(round(float(phi), 6)) % len(PHI_MARKERS)]


@contextlib.contextmanager
def use_style() -> Iterator[None]:
    """Draw inside the project's style (Agg backend, :data:`STYLE`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with plt.rc_context(STYLE):
        yield


def mark_synthetic(
    ax, label: str, *, x: float = 0.02, y: float = 0.02, width: int = 40, va: str = "bottom"
) -> None:
    """Write the synthetic-data ``label`` inside ``ax`` (nothing if ``label`` is empty).

    The text has the gid ``data-label`` so tests can find it in the figure.
    """
    if not label:
        return
    ax.text(
        x,
        y,
        "\n".join(textwrap.wrap(label, width)),
        transform=ax.transAxes,
        ha="left",
        va=va,
        gid="data-label",
        zorder=10,
        **LABEL_STYLE,
    )


def note(ax, text: str, *, x: float = 0.5, y: float = 0.5, width: int = 45) -> None:
    """A grey note inside ``ax`` (e.g. why a fit line is missing)."""
    ax.text(
        x,
        y,
        "\n".join(textwrap.wrap(text, width)),
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize=6.5,
        color="0.35",
        gid="note",
    )


def plain_log_ticks(ax, axis: str = "both", *, minor_labels: bool = True) -> None:
    """Label log-scaled axes with plain numbers (0.1, 1, 10, 2, 5...) inside [1e-3, 1e4) and
    powers of ten outside it; with fewer than three decades in view (and ``minor_labels``),
    the 2 and 5 between them are labelled too."""
    import math

    from matplotlib.ticker import FuncFormatter, LogLocator

    def fmt(value: float, _pos: int) -> str:
        if value == 0 or 1e-3 <= abs(value) < 1e4:
            return f"{value:g}"
        k = math.log10(abs(value))
        if abs(k - round(k)) < 1e-9:
            return f"$10^{{{round(k)}}}$"
        return f"{value:.0e}"

    axes = [ax.xaxis, ax.yaxis] if axis == "both" else [getattr(ax, f"{axis}axis")]
    for a in axes:
        if a.get_scale() != "log":
            continue
        a.set_major_formatter(FuncFormatter(fmt))
        lo, hi = sorted(a.get_view_interval())
        decades = [k for k in range(-30, 30) if lo <= 10.0**k <= hi]
        if minor_labels and lo > 0 and len(decades) < 3:
            # Fewer than three labelled decades: label the 2 and 5 minor ticks too, so that
            # values can be read (a log axis needs at least two labels).
            a.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
            a.set_minor_formatter(FuncFormatter(fmt))
        else:
            a.set_minor_formatter(FuncFormatter(lambda v, p: ""))


def figure_metadata(
    rule: str,
    config_sha256: str,
    inputs: Sequence[str | os.PathLike[str]],
    options: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The metadata record of a figure: rule, config hash, input files (in the order of the
    module's ``INPUTS``), the drawing options, package version."""
    return {
        "rule": str(rule),
        "config_sha256": str(config_sha256),
        "inputs": [str(p) for p in inputs],
        "options": dict(options or {}),
        "sheared_version": full_version(),
    }


def _pdf_metadata(stem: str, meta: Mapping[str, Any]) -> dict[str, str]:
    return {
        "Title": stem,
        "Author": "sheared reproduction pipeline",
        "Creator": f"sheared {meta['sheared_version']}, rule {meta['rule']}",
        "Subject": f"config_sha256 {meta['config_sha256']}",
        "Keywords": json.dumps(dict(meta), sort_keys=True, separators=(",", ":")),
    }


def _png_metadata(stem: str, meta: Mapping[str, Any]) -> dict[str, str]:
    return {
        "Title": stem,
        "Software": f"sheared {meta['sheared_version']}",
        "rule": str(meta["rule"]),
        "config_sha256": str(meta["config_sha256"]),
        "inputs": json.dumps(list(meta["inputs"])),
        "options": json.dumps(dict(meta.get("options", {})), sort_keys=True),
        "sheared_version": str(meta["sheared_version"]),
    }


def save_figure(
    fig,
    stem: str | os.PathLike[str],
    *,
    formats: Sequence[str] = ("pdf", "png"),
    dpi: int = 200,
    metadata: Mapping[str, Any],
) -> list[Path]:
    """Write ``fig`` as ``<stem>.<format>`` for each format, atomically, with ``metadata``
    (from :func:`figure_metadata`); close the figure and return the paths written."""
    import matplotlib.pyplot as plt

    from sheared.netcdf import atomic_path

    needed = {"rule", "config_sha256", "inputs", "sheared_version"}
    if not needed <= set(metadata):
        raise ValueError(f"figure metadata lacks {sorted(needed - set(metadata))}")
    name = Path(stem).name
    paths = []
    try:
        for fmt in formats:
            path = Path(f"{stem}.{fmt}")
            if fmt == "pdf":
                meta: dict[str, str] | None = _pdf_metadata(name, metadata)
            elif fmt == "png":
                meta = _png_metadata(name, metadata)
            else:
                # SVG takes Dublin Core keys; the title and the JSON record suffice there.
                meta = {"Title": name, "Description": json.dumps(dict(metadata))}
            # savefig.* settings are read at save time, so the style applies here too.
            with use_style(), atomic_path(path) as tmp:
                fig.savefig(tmp, format=fmt, dpi=dpi, metadata=meta)
            paths.append(path)
    finally:
        plt.close(fig)
    return paths


def _pdf_string(raw: bytes) -> str:
    """Decode a PDF literal string ``(...)`` body (escapes) or a hex UTF-16 string."""
    out = re.sub(rb"\\([nrtbf()\\])", lambda m: _PDF_ESCAPES[m.group(1)], raw)
    return out.decode("latin-1")


_PDF_ESCAPES = {
    b"n": b"\n",
    b"r": b"\r",
    b"t": b"\t",
    b"b": b"\b",
    b"f": b"\f",
    b"(": b"(",
    b")": b")",
    b"\\": b"\\",
}


def read_figure_metadata(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The metadata record written by :func:`save_figure` (PNG or PDF)."""
    path = Path(path)
    if path.suffix == ".png":
        from PIL import Image

        with Image.open(path) as im:
            text = dict(im.text)
        return {
            "rule": text["rule"],
            "config_sha256": text["config_sha256"],
            "inputs": json.loads(text["inputs"]),
            "options": json.loads(text.get("options", "{}")),
            "sheared_version": text["sheared_version"],
        }
    if path.suffix == ".pdf":
        data = path.read_bytes()
        match = re.search(rb"/Keywords \(((?:[^()\\]|\\.)*)\)", data)
        if not match:
            raise ValueError(f"{path}: no Keywords entry in the PDF info dictionary")
        return json.loads(_pdf_string(match.group(1)))
    raise ValueError(f"{path}: metadata can be read from PNG and PDF files only")


def panel_title(ax, letter: str, text: str = "") -> None:
    """The panel's letter ``(a)`` and its title, left-aligned above the panel."""
    ax.set_title(f"({letter}) {text}".rstrip(), loc="left", fontsize=7.5)


def headroom(ax, fraction: float, axis: str = "y") -> None:
    """Extend the upper limit of ``axis`` so that its top ``fraction`` is empty (room for a
    legend, a note or an inset above the data); works on linear and log axes."""
    import math

    get, set_ = (ax.get_ylim, ax.set_ylim) if axis == "y" else (ax.get_xlim, ax.set_xlim)
    scale = ax.get_yscale() if axis == "y" else ax.get_xscale()
    lo, hi = get()
    if scale == "log":
        span = math.log10(hi / lo)
        set_(lo, lo * 10.0 ** (span / (1.0 - fraction)))
    else:
        set_(lo, lo + (hi - lo) / (1.0 - fraction))


def sr_c_line(ax, sr_c: float, origin: str = "", *, ymax: float = 1.0) -> object:
    """The dotted vertical line at Sr_c, up to ``ymax`` (axes fraction: below a legend band);
    returns it, labelled for the legend (a text next to the line would sit on data)."""
    assumed = "assumed" in origin or "paper" in origin
    label = f"Sr$_c$ = {sr_c:.3g}" + (" (assumed)" if assumed else " (fitted)")
    return ax.axvline(sr_c, ymax=ymax, color="0.45", ls=":", lw=0.9, label=label, zorder=0)


def decade_limits(values) -> tuple[float, float]:
    """Log-axis limits on whole decades around the positive ``values``, at least one decade
    apart (so that the axis carries two labelled powers of ten)."""
    import math

    import numpy as np

    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v > 0)]
    if not v.size:
        return 0.1, 1.0
    lo, hi = math.floor(math.log10(v.min())), math.ceil(math.log10(v.max()))
    return 10.0**lo, 10.0 ** max(hi, lo + 1)
