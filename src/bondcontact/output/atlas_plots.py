"""Figures of the stiffness atlas: the atlas itself, the surrogates' error maps, the DEM codes' defaults.

Drawn from datasets and tables alone, on :class:`matplotlib.figure.Figure` (no pyplot), like
:mod:`bondcontact.output.plotting`.
"""

from __future__ import annotations

import numpy as np

from .plotting import FONT, panel_grid

__all__ = ["atlas_kn", "atlas_errors", "atlas_dem"]


def _nearest_index(values, x) -> int:
    return int(np.argmin(np.abs(np.log(np.asarray(values, dtype=float)) - np.log(x))))


def _equal_pair(atlas, nu: float = 0.25) -> int:
    equal = np.flatnonzero(atlas.poisson.values == atlas.poisson_bond.values)
    return int(equal[np.argmin(np.abs(atlas.poisson.values[equal] - nu))])


def atlas_kn(atlas, closed_form=None, symbol: str = "kn"):
    """kn/(Ep Rp) (or another load's ``symbol``: kt, kb, ks) against Rb/Rp, one panel per gap, one line per
    Ep/Eb (nu = 0.25): FE nodes and closed form."""
    import matplotlib

    with matplotlib.rc_context(FONT):
        sub = atlas.sel(radius_ratio=1.0).isel(poisson_pair=_equal_pair(atlas))
        gaps = sub.gap_ratio.values
        fig, axes, spare = panel_grid(len(gaps))
        lam = np.geomspace(sub.bond_radius_ratio.values[0], 1.0, 200)
        for ax, g in zip(axes, gaps):
            for c, mr in enumerate(sub.modulus_ratio.values):
                v = sub[symbol].sel(gap_ratio=g, modulus_ratio=mr)
                ax.loglog(sub.bond_radius_ratio, v, "o", ms=2.5, color=f"C{c % 10}", label=f"FE, Ep/Eb = {mr:g}")
                if closed_form is not None:
                    ax.loglog(lam, closed_form(lam, mr, g, float(sub.poisson), float(sub.poisson_bond)), "-",
                              lw=0.8, color=f"C{c % 10}")
            ax.set_title(f"Lc/Rp = {g:g}, nu = {float(sub.poisson):g}")
            ax.set_xlabel("Rb/Rp [-]")
            ax.set_ylabel(f"{symbol}/(Ep Rp{'^3' if symbol in ('kt', 'kb') else ''}) [-]")
        handles, labels = axes[0].get_legend_handles_labels()
        if closed_form is not None:
            from matplotlib.lines import Line2D

            handles.append(Line2D([], [], color="k", lw=0.8))
            labels.append("closed form")
        (spare[0] if spare else fig).legend(handles, labels, loc="center" if spare else "outside lower center",
                                            frameon=False)
    return fig


def atlas_errors(sets: dict, title: str = ""):
    """Relative error (%) of the closed form and the evaluator against Rb/Rp and Ep/Eb, by point set.

    ``sets``: {label: (points dict, relative error array)}; points outside the fit are what the numbers
    in the tables summarise.
    """
    import matplotlib

    with matplotlib.rc_context(FONT):
        fig, axes, _ = panel_grid(2, ncols=2)
        markers = ("o", "s", "^", "D", "v")
        for m, (label, (pts, err)) in enumerate(sets.items()):
            for ax, key, xlabel in ((axes[0], "bond_radius_ratio", "Rb/Rp [-]"),
                                    (axes[1], "modulus_ratio", "Ep/Eb [-]")):
                ax.semilogx(pts[key], 100 * np.asarray(err), markers[m % len(markers)], ms=2.5, mfc="none",
                            label=label)
                ax.set_xlabel(xlabel)
        for ax in axes:
            ax.axhline(0.0, color="0.6", lw=0.6)
            ax.set_ylabel("relative error [%]")
        if title:
            fig.suptitle(title)
        # below the panels: inside them the legend hid the points it names
        handles, labels = axes[1].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=min(3, len(labels)), frameon=False)
    return fig


def _coincident(sub, mrs) -> dict:
    """{code: legend label} of the codes to draw: a code whose ratios equal an earlier one's on every panel (the
    same formula and parameter choice, e.g. PFC's and LIGGGHTS' parallel bonds) is drawn once, both named, so that
    no named line lies hidden under another."""
    out: dict = {}
    for code in sub.code.values:
        v = sub.ratio.sel(code=code, modulus_ratio=mrs).values
        same = next((c for c in out if np.allclose(v, sub.ratio.sel(code=c, modulus_ratio=mrs).values,
                                                   rtol=1e-12, atol=0.0, equal_nan=True)), None)
        if same is None:
            out[str(code)] = str(code)
        else:
            out[same] += f" = {code}"
    return out


def atlas_dem(ratios, gap: float = 0.0173, nu: float = 0.25, modulus_ratios=(0.1, 1.0, 10.0)):
    """Each DEM code's default normal stiffness over FE against Rb/Rp, one panel per Ep/Eb."""
    import matplotlib

    with matplotlib.rc_context(FONT):
        sub = ratios.sel(load="normal").isel(gap_ratio=_nearest_index(ratios.gap_ratio, gap),
                                             poisson_pair=_equal_pair(ratios, nu))
        mrs = [float(sub.modulus_ratio.values[_nearest_index(sub.modulus_ratio, m)]) for m in modulus_ratios]
        mrs = list(dict.fromkeys(mrs))
        fig, axes, spare = panel_grid(len(mrs))
        codes = _coincident(sub, mrs)
        markers = ("o", "s", "^", "D", "v", "P", "X", "*")
        for ax, mr in zip(axes, mrs):
            for c, (code, label) in enumerate(codes.items()):
                v = sub.ratio.sel(code=code, modulus_ratio=mr)
                if np.isfinite(v).any():
                    ax.loglog(sub.bond_radius_ratio, v, markers[c % len(markers)] + "-", ms=3, mfc="none", lw=0.8,
                              color=f"C{c % 10}", label=label)
            ax.axhline(1.0, color="k", lw=0.6)
            ax.set_title(f"Ep/Eb = {mr:g}, Lc/Rp = {float(sub.gap_ratio):g}")
            ax.set_xlabel("Rb/Rp [-]")
            ax.set_ylabel("code default / FE, normal [-]")
        handles, labels = axes[0].get_legend_handles_labels()
        (spare[0] if spare else fig).legend(handles, labels, loc="center" if spare else "outside lower center",
                                            frameon=False)
    return fig
