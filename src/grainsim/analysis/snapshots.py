"""Snapshot figures of a collision: a row of panels over time, like a paper
figure. Grains are circles, contacts are segments between grain centres
coloured by kind, broken sintered necks are marked on the grain surface.

A frame is a dict:

* ``positions`` (N, 2), ``radii`` (N,): grain centres and radii, SI units;
  (N, 3) positions are a 3D scene, drawn as its projection onto the x-y
  plane seen from +z with the depth shading of the 3D aggregate pictures
  (:func:`grainsim.aggregates.depth_projection`: the nearest grains darkest,
  drawn last), one depth scale shared by all panels so that motion along z shows;
* ``pairs`` (M, 2) int and ``pair_kinds`` (M,): the contacts and their kind
  (small ints or strings; every kind must be a key of the legend mapping);
* ``broken_sites`` (optional): sequence of (grain index, world angle in
  radians) where a sintered neck broke (2D frames only);
* ``time_label`` (optional): panel title, e.g. "t = 200 T_n".

Drawing uses Matplotlib's object API on an Agg canvas (no pyplot state), and
one collection per layer, so 2048 grains draw in well under a second.
"""

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.colors import to_rgba_array
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from grainsim.io import atomic_output

DEFAULT_CONTACT_STYLES = {
    "sinter": ("sintered neck", "tab:red"),
    "jkr": ("JKR contact", "tab:blue"),
    "rough": ("rough contact", "tab:green"),
}
"""Contact kind -> (legend label, Matplotlib colour)."""

GRAIN_FACE_COLOUR = "0.85"
GRAIN_EDGE_COLOUR = "0.35"
BROKEN_SITE_STYLE = {"marker": "x", "color": "black", "markersize": 3.0, "linestyle": "none"}
PANEL_MARGIN_IN_RADII = 2.0
"""Empty border around the grains, so surface markers are not clipped."""
FIGURE_TEXT_INCHES = 1.2
"""Figure height beyond the panels: titles, axis labels and the legend."""


def plot_snapshots(
    frames,
    path,
    kinds_legend=DEFAULT_CONTACT_STYLES,
    length_unit=None,
    panel_inches=3.0,
    dpi=200,
):
    """Write one PNG with a row of panels, one per frame, on common axes.

    ``kinds_legend`` maps each contact kind to (legend label, colour); a kind
    found in a frame but missing from it raises ValueError (a silent fallback
    colour would hide a mismatch between the simulation's kind codes and the
    figure). The legend lists the kinds that occur. Axes are in units of
    ``length_unit`` (metres; default: the largest grain radius in the frames;
    pass the unshrunk R when grains have shrunk). All panels share one scale
    and one window, the union of all frames, so motion between panels shows.
    The file is written atomically (a temporary file in the same directory,
    then ``os.replace``).
    """
    frames = list(frames)
    if not frames:
        raise ValueError("no frames to plot")
    _check_contact_kinds(frames, kinds_legend)
    if length_unit is None:
        length_unit = max(np.max(frame["radii"]) for frame in frames)
    x_window, y_window = _common_window(frames, length_unit)
    depth_range = _common_depth(frames)

    # Panels follow the window's shape, within bounds so that a thin line of
    # grains still gives a figure of sensible size.
    aspect = (y_window[1] - y_window[0]) / (x_window[1] - x_window[0])
    panel_height = panel_inches * np.clip(aspect, 0.25, 2.0)
    figure = Figure(
        figsize=(panel_inches * len(frames), panel_height + FIGURE_TEXT_INCHES),
        layout="constrained",
    )
    FigureCanvasAgg(figure)
    axes = figure.subplots(1, len(frames), squeeze=False)[0]
    for panel, frame in zip(axes, frames):
        _draw_frame(panel, frame, kinds_legend, length_unit, depth_range)
        panel.set_xlim(x_window)
        panel.set_ylim(y_window)
        panel.set_aspect("equal", adjustable="box")
        panel.set_xlabel("x / R")
    axes[0].set_ylabel("y / R")
    if depth_range is not None:
        figure.suptitle("seen from +z, darker = nearer", fontsize="small")
    for panel in axes[1:]:
        panel.tick_params(labelleft=False)

    handles = _legend_handles(frames, kinds_legend)
    if handles:
        figure.legend(
            handles=handles, loc="outside lower center", ncols=len(handles), frameon=False
        )
    _save_png_atomically(figure, path, dpi)


def plot_snapshot(frame, path, **options):
    """Write one frame as a single-panel PNG; options as for plot_snapshots."""
    plot_snapshots([frame], path, **options)


def _check_contact_kinds(frames, kinds_legend):
    for index, frame in enumerate(frames):
        n_pairs = len(np.asarray(frame["pairs"]).reshape(-1, 2))
        kinds = np.asarray(frame["pair_kinds"])
        if len(kinds) != n_pairs:
            raise ValueError(f"frame {index}: {n_pairs} pairs but {len(kinds)} pair_kinds")
        unknown = sorted(str(kind) for kind in np.unique(kinds) if kind not in kinds_legend)
        if unknown:
            raise ValueError(
                f"frame {index}: contact kinds {unknown} are not in the legend "
                f"(known: {sorted(map(str, kinds_legend))})"
            )


def _common_window(frames, length_unit):
    lows, highs = [], []
    for frame in frames:
        positions = np.asarray(frame["positions"], dtype=float)
        radii = np.asarray(frame["radii"], dtype=float)[:, None]
        lows.append(np.min(positions - radii, axis=0))
        highs.append(np.max(positions + radii, axis=0))
    low = np.min(lows, axis=0) / length_unit - PANEL_MARGIN_IN_RADII
    high = np.max(highs, axis=0) / length_unit + PANEL_MARGIN_IN_RADII
    return (low[0], high[0]), (low[1], high[1])


def _common_depth(frames):
    """(lowest, highest) z over the frames of a 3D scene; None for 2D frames."""
    if np.asarray(frames[0]["positions"]).shape[1] != 3:
        return None
    z = np.concatenate([np.asarray(frame["positions"], dtype=float)[:, 2] for frame in frames])
    return float(z.min()), float(z.max())


def _draw_frame(panel, frame, kinds_legend, length_unit, depth_range=None):
    positions = np.asarray(frame["positions"], dtype=float) / length_unit
    radii = np.asarray(frame["radii"], dtype=float) / length_unit
    pairs = np.asarray(frame["pairs"], dtype=np.int64).reshape(-1, 2)
    faces = GRAIN_FACE_COLOUR
    if depth_range is not None:
        from grainsim.aggregates.plot import depth_projection

        order, positions, faces, pairs = depth_projection(
            positions, pairs, (depth_range[0] / length_unit, depth_range[1] / length_unit))
        radii = radii[order]
    panel.add_collection(
        EllipseCollection(
            2.0 * radii, 2.0 * radii, np.zeros_like(radii),
            units="xy", offsets=positions, offset_transform=panel.transData,
            facecolors=faces, edgecolors=GRAIN_EDGE_COLOUR, linewidths=0.3,
        )
    )

    if len(pairs):
        kinds, kind_of_pair = np.unique(np.asarray(frame["pair_kinds"]), return_inverse=True)
        kind_colours = to_rgba_array([kinds_legend[kind][1] for kind in kinds])
        panel.add_collection(
            LineCollection(positions[pairs], colors=kind_colours[kind_of_pair], linewidths=0.8)
        )

    broken_sites = np.asarray(frame.get("broken_sites", ()), dtype=float).reshape(-1, 2)
    if len(broken_sites) and depth_range is not None:
        raise ValueError("broken neck sites (an angle in the plane) belong to 2D frames; a 3D frame has none")
    if len(broken_sites):
        grains = broken_sites[:, 0].astype(np.int64)
        angles = broken_sites[:, 1]
        on_surface = positions[grains] + radii[grains, None] * np.column_stack(
            (np.cos(angles), np.sin(angles))
        )
        panel.plot(on_surface[:, 0], on_surface[:, 1], **BROKEN_SITE_STYLE)

    panel.set_title(frame.get("time_label", ""))


def _legend_handles(frames, kinds_legend):
    kinds_present = set()
    for frame in frames:
        kinds_present.update(np.unique(np.asarray(frame["pair_kinds"])).tolist())
    handles = [
        Line2D([], [], color=colour, label=label)
        for kind, (label, colour) in kinds_legend.items()
        if kind in kinds_present
    ]
    if any(len(frame.get("broken_sites", ())) for frame in frames):
        handles.append(Line2D([], [], label="broken neck", **BROKEN_SITE_STYLE))
    return handles


def _save_png_atomically(figure, path, dpi):
    with atomic_output(path) as stream:
        figure.savefig(stream, format="png", dpi=dpi)
