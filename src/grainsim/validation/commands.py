"""The ``grainsim validation`` command.

    grainsim validation report [--results validation] [--doc docs/validation.md] [--figures docs/figures/validation]
                               [--aggregates data/aggregates/compacted]
                               [--results3d validation3d] [--doc3d docs/3d.md] [--figures3d docs/figures/3d]

``--results3d``, ``--doc3d`` and ``--figures3d`` default to ``validation3d`` beside RESULTS, ``3d.md``
beside DOC and ``3d`` beside FIGURES; the 3D tables and figures are written only if that document
exists (or is named).
"""

from __future__ import annotations

from pathlib import Path

RESULTS_3D, DOC_3D = "validation3d", "3d.md"
"""Names, beside ``--results`` and ``--doc``, of the 3D stores' folder and of the document with the
table of 3D beside 2D."""


def _cmd_validation(args) -> int:
    from grainsim.validation.report import report

    results_3d = args.results3d or Path(args.results).parent / RESULTS_3D
    doc_3d = args.doc3d or Path(args.doc).parent / DOC_3D
    if args.doc3d is None and not doc_3d.exists():
        doc_3d = None
    result = report(args.results, args.doc, args.figures, args.aggregates, results_3d, doc_3d, args.figures3d)
    for line in result.lines():
        print(line)
    return 0


def add_validation_parser(sub) -> None:
    """Add ``validation`` (with its one action, ``report``) to the ``grainsim`` subparsers ``sub``."""
    v = sub.add_parser("validation", help="validation against the source study: regenerate docs/validation.md (docs/validation.md)")
    actions = v.add_subparsers(dest="action", required=True)
    r = actions.add_parser(
        "report", help="every figure and table of docs/validation.md from the committed campaign stores",
        description="Flush and read every campaign store RESULTS/<name>/results.sqlite, draw the figures into "
                    "FIGURES and rewrite the generated sections of DOC (its prose stays).",
    )
    r.add_argument("--results", default="validation", help="directory of the campaign stores (default validation)")
    r.add_argument("--doc", default="docs/validation.md", help="the document to update (default docs/validation.md)")
    r.add_argument("--figures", default="docs/figures/validation",
                   help="directory of the figures (default docs/figures/validation)")
    r.add_argument("--aggregates", default="data/aggregates/compacted",
                   help="directory of the compacted aggregate files Fig. 6 is drawn from (default data/aggregates/compacted)")
    r.add_argument("--results3d", default=None,
                   help=f"directory of the 3D campaign stores (default {RESULTS_3D} beside RESULTS)")
    r.add_argument("--doc3d", default=None,
                   help=f"the document whose table of 3D beside 2D is rewritten (default {DOC_3D} beside DOC, if it exists)")
    r.add_argument("--figures3d", default=None,
                   help="directory of the figures of 3D beside 2D (default 3d beside FIGURES)")
    r.set_defaults(func=_cmd_validation)
