"""All figures at a glance: their PNGs tiled on one page (results/figures/contact_sheet.png).

Each tile keeps its figure's aspect ratio and carries the file name above it; the sheet is
written atomically with the metadata of :func:`sheared.figures.style.figure_metadata` (the
inputs are the tiled PNGs).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

#: Width of one tile (inches).
TILE_WIDTH_IN = 4.0


def contact_sheet(
    pngs: Sequence[str | os.PathLike[str]],
    output: str | os.PathLike[str],
    *,
    columns: int = 3,
    dpi: int = 150,
    rule: str = "sheared figure contact-sheet",
    config_sha256: str = "unknown",
) -> Path:
    """Tile ``pngs`` (in reading order, ``columns`` per row) into the PNG ``output``."""
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    from sheared.figures.style import figure_metadata, save_figure, use_style

    if not pngs:
        raise ValueError("contact sheet: no figure given")
    if columns < 1:
        raise ValueError(f"contact sheet: columns must be >= 1, got {columns}")
    images = [mpimg.imread(p) for p in pngs]
    rows = math.ceil(len(images) / columns)
    # every tile as tall as the tallest figure at the tile width, plus a title line
    aspect = max(im.shape[0] / im.shape[1] for im in images)
    with use_style():
        fig, axes = plt.subplots(
            rows,
            columns,
            figsize=(TILE_WIDTH_IN * columns, (TILE_WIDTH_IN * aspect + 0.3) * rows),
            squeeze=False,
            layout="constrained",
        )
        for ax in axes.flat:
            ax.set_axis_off()
        for ax, image, path in zip(axes.flat, images, pngs, strict=False):
            ax.imshow(image, interpolation="lanczos")
            ax.set_title(Path(path).name, fontsize=9)
    stem = Path(output).with_suffix("")
    meta = figure_metadata(rule, config_sha256, list(pngs))
    (path,) = save_figure(fig, stem, formats=("png",), dpi=dpi, metadata=meta)
    return path
