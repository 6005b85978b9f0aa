"""A machine check of a drawn figure's layout, as a referee would look at it.

:func:`layout_problems` draws the figure once (so that every extent is the renderer's) and
inspects its artists in display coordinates (pixels):

* ``text overlap``: two visible text elements (titles, labels, tick labels, notes, legend
  entries, annotations) whose extents intersect;
* ``text over spine``: a text element crossing the frame of an axes, or outside the figure;
* ``text over data``: a note, label or annotation inside an axes that covers data points or
  runs across a drawn line of that axes;
* ``legend over data`` / ``inset over data``: a legend (or an inset axes) that covers data
  points, or is crossed by a line, of the axes it sits in;
* ``log ticks``: a log axis with fewer than two labelled ticks in view (an axis whose labels
  are switched off passes only if it shares its limits with a labelled one);
* ``indistinguishable series``: two series in one axes with the same marker, colour, fill
  and line style;
* ``panel letter``: a panel of a multi-panel figure whose title (or a text in it) does not
  start with its letter, ``(a)``, ``(b)``, ...

Data points are the vertices of lines and the offsets of scatter collections that fall inside
the axes (clipped points are not drawn); lines are sampled every pixel between vertices.
Colour maps (``pcolormesh``) and bands (``fill_between``) are background, not data. Three-
dimensional axes are checked for text overlap and the panel letter only: their frame is not a
rectangle and their points are behind each other by design.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

#: Overlaps smaller than this (pixels, in each direction) are rounding, not collisions.
TOLERANCE_PX = 1.0
#: Spacing of the points sampled along a drawn line (pixels).
LINE_STEP_PX = 1.0
PANEL_LETTER = re.compile(r"^\s*\(([a-z])\)")


@dataclass(frozen=True)
class Problem:
    """One layout problem: its kind (module docstring) and what is where, in words."""

    kind: str
    what: str

    def __str__(self) -> str:
        return f"{self.kind}: {self.what}"


def all_axes(fig) -> list:
    """Every visible axes of ``fig``, insets (``ax.child_axes``, not in ``fig.axes``) too."""
    out, todo = [], [ax for ax in fig.axes]
    while todo:
        ax = todo.pop(0)
        if ax.get_visible() and ax not in out:
            out.append(ax)
            todo.extend(ax.child_axes)
    return out


def _is_3d(ax) -> bool:
    return getattr(ax, "name", "") == "3d"


def _is_colorbar(ax) -> bool:
    return hasattr(ax, "_colorbar") or ax.get_label() == "<colorbar>"


def _describe(text) -> str:
    content = text.get_text().replace("\n", " ")
    return repr(content if len(content) <= 40 else content[:37] + "...")


def _drawn_ticks(axis) -> list:
    """The ticks matplotlib draws (those in the view interval); the others keep stale
    positions and are not on the page."""
    if axis.axes is not None and _is_3d(axis.axes):
        # _update_ticks() would move a 3-D axis's labels (their places are set while drawing)
        lo, hi = sorted(axis.get_view_interval())
        span = 1e-9 * (hi - lo)
        ticks = [*axis.majorTicks, *axis.minorTicks]
        return [
            t for t in ticks if t.get_loc() is not None and lo - span <= t.get_loc() <= hi + span
        ]
    return list(axis._update_ticks())


def _tick_labels(ax) -> set:
    labels = set()
    for axis in _axes_axis(ax):
        # the tick lists themselves: get_major_ticks() would make new ticks
        for tick in [*axis.majorTicks, *axis.minorTicks]:
            labels.update((tick.label1, tick.label2))
    return labels


def _texts(fig) -> list:
    """Every drawn, non-empty text of the figure (tick labels included)."""
    from matplotlib.text import Text

    drawn_labels, all_labels = set(), set()
    for ax in all_axes(fig):
        all_labels |= _tick_labels(ax)
        if not ax.axison:  # set_axis_off(): no tick label is drawn
            continue
        for axis in _axes_axis(ax):
            for tick in _drawn_ticks(axis):
                # a 3-D axis draws label1 only
                pair = (tick.label1,) if _is_3d(ax) else (tick.label1, tick.label2)
                drawn_labels.update(lab for lab in pair if lab.get_visible())
    out = []
    for t in fig.findobj(Text):
        if not t.get_visible() or not t.get_text().strip():
            continue
        if t.axes is not None and not t.axes.get_visible():
            continue
        if t in all_labels and t not in drawn_labels:
            continue
        out.append(t)
    return out


def _axes_axis(ax) -> list:
    names = ("xaxis", "yaxis", "zaxis")
    return [getattr(ax, n) for n in names if hasattr(ax, n)]


def _overlap(a, b, tol: float = TOLERANCE_PX) -> bool:
    """Whether two display bboxes intersect by more than ``tol`` in both directions."""
    return min(a.x1, b.x1) - max(a.x0, b.x0) > tol and min(a.y1, b.y1) - max(a.y0, b.y0) > tol


def _inside(inner, outer, tol: float = TOLERANCE_PX) -> bool:
    return (
        inner.x0 >= outer.x0 - tol
        and inner.x1 <= outer.x1 + tol
        and inner.y0 >= outer.y0 - tol
        and inner.y1 <= outer.y1 + tol
    )


def _outside_owners(fig) -> dict:
    """id(text) -> the axes a tick label, axis label or title belongs to (texts drawn
    outside that axes' frame); texts drawn inside an axes (notes, legends) are not keys."""
    owners = {}
    for ax in all_axes(fig):
        for text in (ax.title, ax._left_title, ax._right_title):
            owners[id(text)] = ax
        for axis in _axes_axis(ax):
            owners[id(axis.label)] = ax
            owners[id(axis.get_offset_text())] = ax
            for tick in [*axis.majorTicks, *axis.minorTicks]:
                owners[id(tick.label1)] = ax
                owners[id(tick.label2)] = ax
    return owners


def main_axes(fig) -> list:
    """The panels of ``fig``: visible axes that are neither colour bars nor insets (an inset
    drawn by ``inset_axes`` is not in ``fig.axes``; one added to the figure is caught by its
    frame lying inside another axes')."""
    axes = [ax for ax in fig.axes if ax.get_visible() and ax.axison and not _is_colorbar(ax)]
    return [ax for ax in axes if not _is_inset(ax, axes)]


def _is_inset(ax, axes) -> bool:
    box = ax.get_position()
    for other in axes:
        if other is ax:
            continue
        big = other.get_position()
        if (
            box.x0 >= big.x0
            and box.x1 <= big.x1
            and box.y0 >= big.y0
            and box.y1 <= big.y1
            and box.width * box.height < big.width * big.height
        ):
            return True
    return False


# --------------------------------------------------------------------------------------------
# Data in display coordinates


def _sample_polyline(xy: np.ndarray) -> np.ndarray:
    """Points every :data:`LINE_STEP_PX` along the segments of a display-space polyline."""
    pts = [xy[:1]]
    for p, q in itertools.pairwise(xy):
        n = int(np.ceil(np.hypot(*(q - p)) / LINE_STEP_PX))
        if n > 0 and n < 100000:
            t = np.linspace(0.0, 1.0, n + 1)[1:, None]
            pts.append(p + t * (q - p))
    return np.concatenate(pts) if pts else np.empty((0, 2))


def _series(ax) -> list:
    """The data artists of ``ax``: lines with data and scatter collections."""
    from matplotlib.collections import PathCollection
    from matplotlib.lines import Line2D

    caps = {id(c) for cont in ax.containers for c in _caplines(cont)}
    out = []
    for line in ax.get_lines():
        if id(line) in caps:
            continue
        if isinstance(line, Line2D) and line.get_visible() and len(line.get_xdata()) > 0:
            out.append(line)
    for coll in ax.collections:
        if isinstance(coll, PathCollection) and coll.get_visible() and len(coll.get_offsets()):
            out.append(coll)
    return out


def _caplines(container) -> tuple:
    from matplotlib.container import ErrorbarContainer

    if isinstance(container, ErrorbarContainer):
        return tuple(container.lines[1])
    return ()


def data_points(ax) -> tuple[np.ndarray, np.ndarray]:
    """(markers, line samples): display coordinates of the data points of ``ax`` and of
    points along its drawn lines, restricted to the axes' frame."""
    from matplotlib.collections import LineCollection, PathCollection

    markers, lines = [], []
    for art in _series(ax):
        if isinstance(art, PathCollection):
            xy = art.get_offset_transform().transform(np.asarray(art.get_offsets(), float))
            markers.append(xy)
            continue
        xy = art.get_transform().transform(np.asarray(art.get_xydata(), float))
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if art.get_marker() not in (None, "", "None", " ") and art.get_markersize() > 0:
            markers.append(xy)
        if art.get_linestyle() not in ("None", "", " ") and art.get_linewidth() > 0:
            lines.append(_sample_polyline(xy))
    for coll in ax.collections:
        if isinstance(coll, LineCollection) and coll.get_visible():
            # error bars
            trans = coll.get_transform()
            for seg in coll.get_segments():
                if len(seg):
                    lines.append(_sample_polyline(trans.transform(np.asarray(seg, float))))
    frame = ax.get_window_extent()

    def clip(arrays: list) -> np.ndarray:
        if not arrays:
            return np.empty((0, 2))
        xy = np.concatenate(arrays)
        keep = (
            (xy[:, 0] >= frame.x0)
            & (xy[:, 0] <= frame.x1)
            & (xy[:, 1] >= frame.y0)
            & (xy[:, 1] <= frame.y1)
        )
        return xy[keep]

    return clip(markers), clip(lines)


def _covers(box, xy: np.ndarray, pad: float = 0.0) -> int:
    """How many points of ``xy`` lie inside ``box`` shrunk by ``TOLERANCE_PX - pad``."""
    if xy.size == 0:
        return 0
    t = TOLERANCE_PX - pad
    inside = (
        (xy[:, 0] > box.x0 + t)
        & (xy[:, 0] < box.x1 - t)
        & (xy[:, 1] > box.y0 + t)
        & (xy[:, 1] < box.y1 - t)
    )
    return int(inside.sum())


# --------------------------------------------------------------------------------------------
# The checks


def _panel_name(ax, panels: list) -> str:
    title = " ".join(ax.get_title(loc=loc) for loc in ("left", "center", "right")).strip()
    if title:
        return f"panel {title[:30]!r}"
    if ax in panels:
        return f"panel {panels.index(ax) + 1}"
    return "inset" if ax.get_label() != "<colorbar>" else "colour bar"


def _check_texts(fig, renderer, texts, panels) -> Iterator[Problem]:
    boxes = {t: t.get_window_extent(renderer) for t in texts}
    for a, b in itertools.combinations(texts, 2):
        if _overlap(boxes[a], boxes[b]):
            yield Problem("text overlap", f"{_describe(a)} and {_describe(b)}")
    fig_box = fig.bbox
    # an axes drawn without its frame (a legend's holder) has no spine to cross
    axes = [ax for ax in all_axes(fig) if not _is_3d(ax) and ax.axison]
    owners = _outside_owners(fig)
    for t in texts:
        box = boxes[t]
        if not _inside(box, fig_box):
            yield Problem("text over spine", f"{_describe(t)} runs outside the figure")
        owner = owners.get(id(t))
        for ax in axes:
            if ax is owner or (owner is not None and _is_3d(owner)):
                continue
            if _is_colorbar(ax) and owner is not None:
                continue
            frame = ax.get_window_extent(renderer)
            if _overlap(box, frame) and not _inside(box, frame):
                yield Problem(
                    "text over spine",
                    f"{_describe(t)} crosses the frame of {_panel_name(ax, panels)}",
                )
    # texts inside axes (notes, annotations) must not cover that axes' data
    for ax in axes:
        markers, lines = data_points(ax)
        for t in ax.texts:
            if t not in boxes:
                continue
            n_m, n_l = _covers(boxes[t], markers), _covers(boxes[t], lines)
            if n_m or n_l:
                yield Problem(
                    "text over data",
                    f"{_describe(t)} in {_panel_name(ax, panels)} covers "
                    f"{n_m} data point(s) and {n_l} line sample(s)",
                )


def _check_legends_and_insets(fig, renderer, panels) -> Iterator[Problem]:
    for ax in all_axes(fig):
        if _is_3d(ax) or _is_colorbar(ax):
            continue
        markers, lines = data_points(ax)
        leg = ax.get_legend()
        covering = []
        if leg is not None and leg.get_visible():
            covering.append(("legend over data", "the legend", leg.get_window_extent(renderer)))
        for child in ax.child_axes:
            if child.get_visible():
                box = child.get_tightbbox(renderer) or child.get_window_extent(renderer)
                covering.append(("inset over data", "an inset", box))
        for kind, name, box in covering:
            n_m, n_l = _covers(box, markers), _covers(box, lines)
            if n_m or n_l:
                yield Problem(
                    kind,
                    f"{name} of {_panel_name(ax, panels)} covers {n_m} data point(s) and "
                    f"{n_l} line sample(s)",
                )


def _labelled_ticks(axis) -> list[str]:
    labels = []
    for tick in _drawn_ticks(axis):
        for lab in (tick.label1, tick.label2):
            if lab.get_visible() and lab.get_text().strip():
                labels.append(lab.get_text())
                break
    return labels


def _check_log_axes(fig, panels) -> Iterator[Problem]:
    for ax in all_axes(fig):
        if _is_3d(ax):
            continue
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            if axis.get_scale() != "log":
                continue
            labels = _labelled_ticks(axis)
            if len(labels) >= 2:
                continue
            shared = ax.get_shared_x_axes() if name == "x" else ax.get_shared_y_axes()
            siblings = [s for s in shared.get_siblings(ax) if s is not ax]
            if not labels and any(
                len(_labelled_ticks(s.xaxis if name == "x" else s.yaxis)) >= 2 for s in siblings
            ):
                continue
            yield Problem(
                "log ticks",
                f"the log {name} axis of {_panel_name(ax, panels)} labels "
                f"{len(labels)} tick(s) {labels}",
            )


def _style_of(art) -> tuple:
    from matplotlib.colors import to_hex
    from matplotlib.lines import Line2D

    def hexes(value) -> str:
        arr = np.atleast_2d(np.asarray(value, dtype=object))
        try:
            return ",".join(sorted({to_hex(c, keep_alpha=False) for c in arr}))
        except (ValueError, TypeError):
            return str(value)

    if isinstance(art, Line2D):
        marker = art.get_marker()
        marker = "" if marker in (None, "None", " ", "") else str(marker)
        ls = art.get_linestyle()
        ls = "" if ls in ("None", " ", "") else ls
        face = art.get_markerfacecolor() if marker else ""
        face = to_hex(face) if marker and face not in ("none", "None") else "none"
        return (marker, to_hex(art.get_color()), face, ls)
    paths = art.get_paths()
    marker = f"path{len(paths[0].vertices)}" if paths else ""
    return (marker, hexes(art.get_edgecolor()), hexes(art.get_facecolor()), "")


def _check_series(fig, panels) -> Iterator[Problem]:
    for ax in all_axes(fig):
        if _is_3d(ax):
            continue
        seen: dict[tuple, object] = {}
        for art in _series(ax):
            key = _style_of(art)
            label = art.get_label()
            if key in seen:
                other = seen[key]
                yield Problem(
                    "indistinguishable series",
                    f"{_panel_name(ax, panels)}: {other.get_label()!r} and {label!r} share "
                    f"marker, colour, fill and line style {key}",
                )
            else:
                seen[key] = art


def _check_panel_letters(fig, panels) -> Iterator[Problem]:
    if len(panels) < 2:
        return
    letters = []
    for ax in panels:
        titles = [ax.get_title(loc=loc) for loc in ("left", "center", "right")]
        candidates = [*titles, *(t.get_text() for t in ax.texts)]
        found = [m.group(1) for c in candidates if (m := PANEL_LETTER.match(c))]
        if not found:
            yield Problem("panel letter", f"{_panel_name(ax, panels)} carries no letter")
        else:
            letters.append(found[0])
    if len(set(letters)) < len(letters):
        yield Problem("panel letter", f"letters repeat: {sorted(letters)}")


def layout_problems(fig) -> list[Problem]:
    """Every layout problem of ``fig`` (module docstring), in a stable order; [] if none.

    Call it inside the style the figure is saved with (:func:`sheared.figures.style.use_style`):
    fonts are resolved when the figure is drawn."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    panels = main_axes(fig)
    texts = _texts(fig)
    problems: list[Problem] = []
    for check in (
        _check_texts(fig, renderer, texts, panels),
        _check_legends_and_insets(fig, renderer, panels),
        _check_log_axes(fig, panels),
        _check_series(fig, panels),
        _check_panel_letters(fig, panels),
    ):
        problems.extend(check)
    return problems


def format_problems(name: str, problems: Iterable[Problem]) -> str:
    """The problems of figure ``name``, one per line."""
    problems = list(problems)
    if not problems:
        return f"{name}: layout ok"
    return "\n".join([f"{name}: {len(problems)} layout problem(s)", *(f"  {p}" for p in problems)])
