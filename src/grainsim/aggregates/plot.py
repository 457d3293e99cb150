"""Pictures of aggregates: grains as circles, contacts as lines between centres.

`draw_grains` draws onto any matplotlib Axes (also collision snapshots, where
contacts of different kinds get different colours); `plot_aggregate` writes a
PNG of one aggregate. A 3D aggregate is drawn as its projection onto the x-y
plane seen from +z (`depth_projection`): grains in order of z, the farthest
first, so that a nearer grain covers a farther one, and shaded by depth, the
nearest in the full grain colour and the farthest faded towards white.
Only the Agg canvas is used, never pyplot, so nothing depends on a display or
on pyplot's global figure state.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .aggregate import Aggregate
from grainsim.io import atomic_output

CONTACT_COLORS = {"jkr": "tab:red", "sinter": "tab:blue", "rough": "tab:orange"}
# For kinds not in CONTACT_COLORS (or the caller's mapping), in order of appearance.
_SPARE_COLORS = ("tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")
_PLAIN_CONTACT_COLOR = "black"
GRAIN_FACE_COLOR = "#c6dbef"
GRAIN_EDGE_COLOR = "#4a6d8c"
NEAR_FACE_COLOR = "#2b5c8a"
"""Face colour of the nearest grains of a 3D picture; the farthest are FAR_FADE of the way to white."""
FAR_FADE = 0.85


def depth_projection(positions: np.ndarray, contacts: np.ndarray | None = None, depth_range=None):
    """A 3D aggregate's picture seen from +z: returns (order, xy, faces, contacts): ``order`` the
    grains from the farthest (lowest z) to the nearest, ``xy`` their (N, 2) projected centres in
    that order, ``faces`` their (N, 4) RGBA face colours (NEAR_FACE_COLOR at the largest z,
    faded linearly in z towards white, by FAR_FADE at the smallest), ``contacts`` renumbered
    in that order (None stays None). ``depth_range`` (low, high) sets the z of the farthest and
    the nearest shade (default: the positions' own; several pictures compared side by side share one)."""
    positions = np.asarray(positions, dtype=float)
    order = np.argsort(positions[:, 2], kind="stable")
    z = positions[order, 2]
    if depth_range is None:
        depth_range = (z[0], z[-1]) if len(z) else (0.0, 0.0)
    low, high = depth_range
    span = high - low
    farness = np.clip((high - z) / span, 0.0, 1.0) if span > 0 else np.zeros(len(z))
    near = np.array(to_rgba(NEAR_FACE_COLOR))
    faces = near + FAR_FADE * farness[:, None] * (np.array([1.0, 1.0, 1.0, 1.0]) - near)
    if contacts is not None:
        rank = np.empty(len(order), dtype=np.int64)
        rank[order] = np.arange(len(order))
        contacts = rank[np.asarray(contacts, dtype=np.int64)]
    return order, positions[order, :2], faces, contacts


def _colors_for_kinds(kinds: Sequence[str], contact_colors: Mapping[str, str] | None) -> dict[str, str]:
    colors = {**CONTACT_COLORS, **(contact_colors or {})}
    spare = itertools.cycle(_SPARE_COLORS)
    return {kind: colors[kind] if kind in colors else next(spare) for kind in dict.fromkeys(kinds)}


def draw_grains(
    ax: Axes,
    positions: np.ndarray,
    radii: np.ndarray,
    contacts: np.ndarray | None = None,
    contact_kinds: Sequence[str] | None = None,
    *,
    unit: float = 1.0,
    contact_colors: Mapping[str, str] | None = None,
    grain_face_color: str | np.ndarray = GRAIN_FACE_COLOR,
    grain_edge_color: str = GRAIN_EDGE_COLOR,
    contact_width: float = 0.6,
    legend: bool = True,
) -> None:
    """Draw grains as circles and contacts as lines between centres on `ax`.

    Args:
        ax: the Axes to draw on; its aspect is set equal and its limits fit the grains.
        positions: (N, 2) grain centres, in the same length unit as `radii`.
        radii: (N,) grain radii.
        contacts: optional (M, 2) index pairs to join by lines.
        contact_kinds: optional M labels (e.g. "jkr", "sinter", "rough"), one
            colour per kind and a legend entry each; without them all
            contacts are black.
        unit: lengths are divided by this before drawing (pass R to get axes
            in units of the grain radius).
        contact_colors: colour per kind, overriding `CONTACT_COLORS`; kinds
            named nowhere get spare colours.
        grain_face_color, grain_edge_color: circle fill (one colour, or one RGBA row per
            grain) and outline.
        contact_width: line width of contacts, points.
        legend: add a legend for the contact kinds (when there are kinds).
    """
    centres = np.asarray(positions, dtype=float) / unit
    scaled_radii = np.asarray(radii, dtype=float) / unit
    # EllipseCollection sizes circles in data units ("xy"), one artist for all
    # grains: thousands of grains draw as fast as one.
    grains = EllipseCollection(
        widths=2 * scaled_radii,
        heights=2 * scaled_radii,
        angles=np.zeros(len(scaled_radii)),
        units="xy",
        offsets=centres,
        offset_transform=ax.transData,
        facecolors=grain_face_color,
        edgecolors=grain_edge_color,
        linewidths=0.3,
    )
    ax.add_collection(grains)
    if contacts is not None and len(contacts):
        contacts = np.asarray(contacts)
        segments = np.stack([centres[contacts[:, 0]], centres[contacts[:, 1]]], axis=1)
        if contact_kinds is None:
            colors = [_PLAIN_CONTACT_COLOR] * len(contacts)
        else:
            kind_colors = _colors_for_kinds(contact_kinds, contact_colors)
            colors = [kind_colors[kind] for kind in contact_kinds]
            if legend:
                handles = [Line2D([], [], color=color, lw=2 * contact_width) for color in kind_colors.values()]
                ax.legend(handles, list(kind_colors), loc="upper right", fontsize="small")
        ax.add_collection(LineCollection(segments, colors=colors, linewidths=contact_width))
    # Collections do not update the data limits reliably; set them from the grains.
    if len(centres):
        lower = (centres - scaled_radii[:, None]).min(axis=0)
        upper = (centres + scaled_radii[:, None]).max(axis=0)
        margin = 0.03 * (upper - lower).max()
        ax.set_xlim(lower[0] - margin, upper[0] + margin)
        ax.set_ylim(lower[1] - margin, upper[1] + margin)
    ax.set_aspect("equal")


def _default_title(agg: Aggregate) -> str:
    generator = agg.provenance.get("generator", "aggregate")
    seed = agg.provenance.get("seed")
    return f"{generator}, N = {agg.n_grains}" + ("" if seed is None else f", seed {seed}")


def plot_aggregate(
    agg: Aggregate,
    path: str | os.PathLike,
    title: str | None = None,
    contact_colors: Mapping[str, str] | None = None,
) -> None:
    """Write a PNG picture of `agg` to `path`, atomically.

    Axes are in units of the mean grain radius R. Contacts are coloured by
    `agg.contact_model` when it is set (see `draw_grains`). `title` defaults
    to the generator, grain count and seed from the provenance. A 3D
    aggregate is drawn as seen from +z, shaded by depth (`depth_projection`).
    """
    unit = float(np.mean(agg.radii))
    figure = Figure(figsize=(7.0, 7.0), layout="constrained")
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    kinds = None if agg.contact_model is None else list(agg.contact_model)
    positions, radii, contacts, faces = agg.positions, agg.radii, agg.contacts, GRAIN_FACE_COLOR
    if agg.dimensions == 3:
        order, positions, faces, contacts = depth_projection(agg.positions, agg.contacts)
        radii = agg.radii[order]
    draw_grains(ax, positions, radii, contacts, kinds, unit=unit, contact_colors=contact_colors,
                grain_face_color=faces)
    ax.set_xlabel("x / R")
    ax.set_ylabel("y / R")
    heading = _default_title(agg) if title is None else title
    ax.set_title(heading + ("\nseen from +z, darker = nearer" if agg.dimensions == 3 else ""))
    with atomic_output(path) as stream:
        figure.savefig(stream, format="png", dpi=150)
