"""How raygait's results show themselves: ``repr`` (the numbers a person
looks for) and Jupyter's ``_repr_html_`` (a small table and an inline SVG:
the fit against the track, or the strain map). The Rust classes call
:func:`text` and :func:`html`; nothing here computes a result."""

from __future__ import annotations

import html as _html
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

_W, _H, _PAD = 360.0, 220.0, 24.0


def _num(v: Any, digits: int = 4) -> str:
    if v is None:
        return "None"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)


def _rows_html(title: str, rows: Sequence[Tuple[str, Any]]) -> str:
    body = "".join(
        f"<tr><th style='text-align:left'>{_html.escape(k)}</th>"
        f"<td style='text-align:right'>{_html.escape(_num(v))}</td></tr>"
        for k, v in rows
    )
    return f"<table><caption>{_html.escape(title)}</caption>{body}</table>"


def _scale(lo: float, hi: float, a: float, b: float) -> Callable[[float], float]:
    span = (hi - lo) or 1.0
    return lambda v: a + (v - lo) / span * (b - a)


def _svg(inner: str, caption: str) -> str:
    return (
        f"<svg xmlns='http://www.w3.org/2000/svg' width='{_W:.0f}' height='{_H:.0f}' "
        f"viewBox='0 0 {_W:.0f} {_H:.0f}' role='img'><title>{_html.escape(caption)}</title>"
        f"<rect width='100%' height='100%' fill='white'/>{inner}"
        f"<text x='{_PAD}' y='14' font-size='11'>{_html.escape(caption)}</text></svg>"
    )


def fit_svg(curves: Dict[str, Any]) -> str:
    """The model (lines) against the track (dots) over one cycle, every
    station on one axis, z / chord up: the figure of ``raygait fit --plot``
    in miniature."""
    cycle: List[float] = list(curves["cycle"])
    model: List[List[float]] = [list(m) for m in curves["model"]]
    data: List[List[Tuple[float, float]]] = [list(d) for d in curves["data"]]
    zs = [z for m in model for z in m] + [z for d in data for _, z in d]
    sx = _scale(0.0, 1.0, _PAD, _W - _PAD)
    sy = _scale(min(zs), max(zs), _H - _PAD, _PAD)
    parts = []
    for i, (m, d) in enumerate(zip(model, data)):
        hue = int(360 * i / max(len(model), 1))
        colour = f"hsl({hue},70%,40%)"
        dots = "".join(f"<circle cx='{sx(p):.1f}' cy='{sy(z):.1f}' r='1.5' fill='{colour}' "
                       f"fill-opacity='0.5'/>" for p, z in d)
        line = " ".join(f"{sx(p):.1f},{sy(z):.1f}" for p, z in zip(cycle, m))
        parts.append(f"{dots}<polyline points='{line}' fill='none' stroke='{colour}'/>")
    return _svg("".join(parts), "fit: model (lines) and track (dots), z / chord over a cycle")


def strain_svg(points: Sequence[Tuple[float, float]], values: Sequence[float],
               caption: str) -> str:
    """Link midpoints (x span-wise, y chord-wise, mm; the leading edge up)
    coloured by ``values`` (0 white, 1 and above red): a strain map."""
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    sx = _scale(min(xs), max(xs), _PAD, _W - _PAD)
    sy = _scale(min(ys), max(ys), _PAD + 6, _H - _PAD)
    dots = []
    for (x, y), v in zip(points, values):
        f = max(0.0, min(1.0, v))
        shade = int(255 * (1.0 - f))
        dots.append(f"<circle cx='{sx(x):.1f}' cy='{sy(y):.1f}' r='3' "
                    f"fill='rgb(255,{shade},{shade})' stroke='#888' stroke-width='0.3'/>")
    return _svg("".join(dots), caption)


def _fit_rows(fit: Any) -> List[Tuple[str, Any]]:
    g = fit.gait
    ci = fit.ci95
    rows: List[Tuple[str, Any]] = [("status", fit.status), ("success", fit.success),
                                   ("nit", fit.nit), ("nrmse", fit.nrmse)]
    for name, value in (("theta_max_deg", g.theta_max_deg), ("nc", g.nc), ("ns", g.ns),
                        ("delta_deg", g.delta_deg), ("phase", g.phase),
                        ("period_s", fit.period_s)):
        band = ci.get(name)
        shown = _num(value) if band is None else f"{_num(value)} [{_num(band[0])}, {_num(band[1])}]"
        rows.append((name, shown))
    if fit.feasible is not None:
        rows.append(("feasible", fit.feasible))
    return rows


def link_points(skel: Any, links: Any) -> List[Tuple[float, float]]:
    """Rest-pose midpoints (x, y, mm) of each link (r,s)-(r+1,s)."""
    joints = skel.joints
    row = {(int(r), int(j)): k for k, (r, j) in enumerate(joints[:, :2])}
    pts = []
    for r, s in links:
        a, b = joints[row[(int(r), int(s))]], joints[row[(int(r) + 1, int(s))]]
        pts.append((0.5 * (a[2] + b[2]), 0.5 * (a[3] + b[3])))
    return pts


def text(obj: Any) -> str:
    """The repr of a raygait result."""
    kind = type(obj).__name__
    if kind == "Fit":
        g = obj.gait
        return (f"<raygait.Fit {obj.status}: theta_max {g.theta_max_deg:.4g} deg, Nc {g.nc:.4g}, "
                f"Ns {g.ns:.4g}, delta {g.delta_deg:.4g} deg, period {obj.period_s:.4g} s; "
                f"nrmse {100 * obj.nrmse:.3g}%, nit {obj.nit}, {len(obj.warnings)} warning(s)>")
    if kind == "MaxAmp":
        g = obj.gait
        return (f"<raygait.MaxAmp {obj.status}: theta_max {g.theta_max_deg:.4g} deg, "
                f"amplitude {obj.amplitude_mm:.4g} mm, binding region {obj.binding_region}>")
    if kind == "Simulation":
        peak = float(obj.peak_strain.max()) if len(obj.peak_strain) else float("nan")
        return (f"<raygait.Simulation {len(obj.peak_strain)} links: peak strain {100 * peak:.3g}%, "
                f"margin amplitude {obj.margin_amplitude_mm:.4g} mm, up:down {_num(obj.up_down_ratio)}>")
    if kind == "Verdict":
        worst = max(obj.regions, key=lambda r: r["peak_strain"] / r["limit"], default=None)
        load = "" if worst is None else (
            f"; most loaded region {worst['name']} at "
            f"{100 * worst['peak_strain'] / worst['limit']:.3g}% of its limit")
        return (f"<raygait.Verdict {'feasible' if obj.feasible else 'NOT feasible'} at level "
                f"{obj.level:g}: exceed area {100 * obj.exceed_area_fraction:.3g}%{load}>")
    if kind == "Envelope":
        (xn, xs), (yn, ys) = obj.x, obj.y
        grid = obj.theta_max_deg
        feasible = int((grid == grid).sum())
        return (f"<raygait.Envelope {xn} x {yn}: {len(xs)} x {len(ys)} cells, {feasible} with a "
                f"feasible gait>")
    return f"<raygait.{kind}>"


def html(obj: Any) -> str:
    """Jupyter's view of a raygait result: a table and, where there is one,
    the figure as inline SVG."""
    kind = type(obj).__name__
    title = text(obj)
    if kind == "Fit":
        figure = fit_svg(obj.curves(obj.skeleton, obj.track, 120))
        return f"<div>{_rows_html(title, _fit_rows(obj))}{figure}</div>"
    if kind == "MaxAmp":
        g = obj.gait
        rows = [("status", obj.status), ("success", obj.success), ("theta_max_deg", g.theta_max_deg),
                ("nc", g.nc), ("ns", g.ns), ("delta_deg", g.delta_deg),
                ("amplitude_mm", obj.amplitude_mm), ("binding_region", obj.binding_region)]
        return f"<div>{_rows_html(title, rows)}</div>"
    if kind == "Simulation":
        rows = [("links", len(obj.peak_strain)), ("peak strain", float(obj.peak_strain.max())),
                ("margin amplitude (mm)", obj.margin_amplitude_mm),
                ("up:down", obj.up_down_ratio)]
        top = max(float(obj.peak_strain.max()), 1e-300)
        figure = strain_svg(link_points(obj.skeleton, obj.links),
                            [v / top for v in obj.peak_strain],
                            "peak link strain over the cycle, rest planform (red: the largest)")
        return f"<div>{_rows_html(title, rows)}{figure}</div>"
    if kind == "Verdict":
        rows = [(r["name"], f"{100 * r['peak_strain']:.3g}% of {100 * r['limit']:.3g}%")
                for r in obj.regions]
        return f"<div>{_rows_html(title, rows)}</div>"
    if kind == "Envelope":
        (xn, xs), (yn, ys) = obj.x, obj.y
        grid = obj.theta_max_deg
        pts, vals = [], []
        top = float(max((v for v in grid.flat if v == v), default=1.0)) or 1.0
        for i, yv in enumerate(ys):
            for j, xv in enumerate(xs):
                v = grid[i, j]
                pts.append((float(xv), float(yv)))
                vals.append(0.0 if v != v else float(v) / top)
        figure = strain_svg(pts, vals, f"largest feasible theta_max over {xn} (across), {yn} (down)")
        return f"<div>{_rows_html(title, [('cells', grid.size)])}{figure}</div>"
    return f"<pre>{_html.escape(title)}</pre>"
