"""From a DeepLabCut track to the headroom of the gait it shows.

    python python/examples/video_to_headroom.py [--out fit.png]

Run from the repository root. Reads the synthetic DeepLabCut file
data/tracks/dlc_example.csv (its stations and scale in
data/tracks/dlc_example.toml), fits the gait, judges it against the cownose
regional limits, asks maxamp how far theta_max can grow with the fitted Nc,
Ns and delta, and draws the fit (when matplotlib is installed).
"""

import argparse

import pandas as pd

import raygait as rg


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/video_to_headroom.png", help="figure file")
    args = ap.parse_args()

    # DeepLabCut's output as pandas reads it (read_hdf for its .h5 files).
    dlc = pd.read_csv("data/tracks/dlc_example.csv", header=[0, 1, 2], index_col=0, comment="#")
    track = rg.read_deeplabcut(dlc, config="data/tracks/dlc_example.toml")
    skel = rg.Skeleton.from_csv("data/skeletons/cownose.csv")
    regions = rg.Regions.from_toml("data/regions/cownose.toml")

    fit = rg.fit(skel, track)
    g = fit.gait
    print(f"fit: {fit.status}, nrmse {100 * fit.nrmse:.2f}%, period {fit.period_s:.3f} s")
    print(f"     theta_max {g.theta_max_deg:.3f} deg (95% CI {fit.ci95['theta_max_deg']}),"
          f" Nc {g.nc:.3f}, Ns {g.ns:.3f}, delta {g.delta_deg:.3f} deg")

    v = rg.verdict(skel, g, regions)
    worst = max(v.regions, key=lambda r: r["peak_strain"] / r["limit"])
    print(f"verdict: {'feasible' if v.feasible else 'NOT feasible'};"
          f" most loaded region {worst['name']} at {100 * worst['peak_strain'] / worst['limit']:.0f}% of its limit")

    best = rg.maxamp(skel, regions, fix={"nc": g.nc, "ns": g.ns, "delta_deg": g.delta_deg})
    now = rg.simulate(skel, g, positions=False).margin_amplitude_mm
    print(f"headroom: theta_max up to {best.gait.theta_max_deg:.3f} deg ({best.status}),"
          f" tip amplitude {best.amplitude_mm:.1f} mm (the fitted gait flaps {now:.1f} mm);"
          f" binding region {best.binding_region}")

    # The figure is optional: mypy --strict passes with or without matplotlib.
    try:
        import matplotlib  # type: ignore[import-not-found, unused-ignore]

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt  # type: ignore[import-not-found, unused-ignore]
    except ImportError:
        print("matplotlib is not installed: no figure (pip install matplotlib)")
        return
    c = fit.curves(skel, track)
    n = len(c["stations"])
    cols = 3 if n > 3 else n
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, sharex=True, sharey=True, squeeze=False,
                             figsize=(4.2 * cols, 3.0 * rows + 1.2), layout="constrained")
    band = c["band"] or [None] * n
    for ax, station, model, data, b in zip(axes.flat, c["stations"], c["model"], c["data"], band):
        if b is not None:
            lo, hi = zip(*b)
            ax.fill_between(c["cycle"], lo, hi, color="C1", alpha=0.3, lw=0,
                            label="95% band of the model")
        ph, z = zip(*data)
        ax.plot(ph, z, ".", ms=3, color="0.35", label="tracked")
        ax.plot(c["cycle"], model, "-", color="C3", lw=1.5, label="fitted model")
        ax.set_title(f"station {station:.2f} of the chord", fontsize="medium")
        ax.grid(alpha=0.3)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("z / chord")
    for ax in axes[-1, :]:
        ax.set_xlabel("gait cycle (fraction)")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels))
    fig.suptitle(f"theta_max {g.theta_max_deg:.2f} deg, Nc {g.nc:.2f}, Ns {g.ns:.2f},"
                 f" delta {g.delta_deg:.2f} deg; nrmse {100 * fit.nrmse:.1f}%")
    import os

    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
