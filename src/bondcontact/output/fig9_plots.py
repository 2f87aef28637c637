"""Fig. 9 and its convergence figure: the finite-strain force against the linear one, per law and fillet.

Drawn from the Fig. 9 dataset alone, on :class:`matplotlib.figure.Figure` (no pyplot), like
:mod:`bondcontact.output.plotting` (split from it).
"""

from __future__ import annotations

import string

from .plotting import FONT, LEGEND_HEIGHT_IN, PANEL_HEIGHT_IN, PANEL_WIDTH_IN, axis_label

__all__ = ["LAW_STYLES", "fig9", "fig9_convergence"]


#: how the finite-strain laws are drawn (Fig. 9)
LAW_STYLES = {"neo_hookean": {"color": "C3", "label": "neo-Hookean"},
              "saint_venant_kirchhoff": {"color": "C0", "label": "St Venant-Kirchhoff"}}


def _shared_legend(fig, axes, ncols: int) -> None:
    """One legend below the panels with every distinct label of ``axes``, in order of appearance."""
    handles, labels = [], []
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    fig.legend(handles, labels, loc="outside lower center", frameon=False, ncols=ncols, fontsize=6.5)


def _fig9_cases(ds):
    """``ds`` with the dimensions modulus_ratio, law and fillet_ratio (a single case gets them of length 1)."""
    if "modulus_ratio" in ds.dims:
        return ds
    return ds.expand_dims(["modulus_ratio", "law", "fillet_ratio"])


def _reference_fillet(ds) -> float:
    """The fillet drawn beside the sharp edge: the middle of the nonzero radii (none: 0)."""
    radii = sorted(float(x) for x in ds["fillet_ratio"].values if float(x) > 0)
    return radii[len(radii) // 2] if radii else 0.0


def fig9(ds, at: float = 0.04):
    """Fig. 9: F against h/Rp (left) and the finite-strain difference (right), one row per Ep/Eb.

    ``ds`` is :func:`bondcontact.studies.fig9.curve_dataset`'s or
    :func:`~bondcontact.studies.fig9.merge_curves`'.  Each curve is the best
    estimate at each h (the finest mesh of the unbroken run that reached it):
    linear (dashed), each law (colour), with the paper's sharp edge (thin) and
    with a fillet at the bond's edge (thick); a cross where a path ends at a
    limit point.  The paper's overlap ``at`` and the 1 % level are dotted.
    """
    import numpy as np
    from matplotlib import rc_context
    from matplotlib.figure import Figure

    from ..analytical import force_paper

    ds = _fig9_cases(ds)
    h = ds["overlap_ratio"]
    x = np.concatenate([[0.0], h.values])
    rho_ref = _reference_fillet(ds)
    Ep, Rp = float(ds.particle_modulus), float(ds.particle_radius)
    mrs = ds["modulus_ratio"].values
    with rc_context(FONT):
        fig = Figure(figsize=(2 * PANEL_WIDTH_IN + 0.6, PANEL_HEIGHT_IN * len(mrs) + LEGEND_HEIGHT_IN),
                     layout="constrained")
        axes = fig.subplots(len(mrs), 2, squeeze=False)
        for row, mr in enumerate(mrs):
            ax_f, ax_d = axes[row]
            for rho, lw in sorted({(0.0, 0.8), (rho_ref, 1.8)}):
                if rho not in ds["fillet_ratio"].values:
                    continue
                edge = "sharp edge" if rho == 0 else f"fillet {rho:g} Rp"
                for law in ds["law"].values:
                    c = ds.sel(modulus_ratio=mr, law=law, fillet_ratio=rho)
                    if not np.any(np.isfinite(c["normal_force_linear"].values)):
                        continue
                    style = LAW_STYLES.get(str(law), {"color": "C2", "label": str(law)})
                    Fn = np.concatenate([[0.0], force_paper(c["normal_force_nonlinear"].values, Ep, Rp)])
                    rd = np.concatenate([[0.0], 100.0 * c["relative_difference"].values])
                    label = f"{style['label']}, {edge}"
                    ax_f.plot(x, Fn, color=style["color"], lw=lw, label=label)
                    ax_d.plot(x, rd, color=style["color"], lw=lw, label=label)
                    last = np.flatnonzero(np.isfinite(rd))[-1]
                    if last < rd.size - 1:
                        ax_d.plot(x[last], rd[last], marker="x", color=style["color"], linestyle="none")
                c = ds.sel(modulus_ratio=mr, fillet_ratio=rho).isel(law=0)
                Fl = np.concatenate([[0.0], force_paper(c["normal_force_linear"].values, Ep, Rp)])
                ax_f.plot(x, Fl, color="0.2", linestyle="--", lw=lw, label=f"linear, {edge}")
            bond = "stiffer" if mr < 1 else "softer"
            letters = string.ascii_lowercase[2 * row: 2 * row + 2]
            ax_f.set_title(f"{letters[0]})  Ep/Eb = {mr:g}: bond {bond} than particles", loc="left")
            ax_d.set_title(f"{letters[1]})  finite strain / linear - 1", loc="left")
            ax_f.set_ylabel(axis_label(ds["force_paper_linear"], name_attr="quantity"))
            ax_f.set_ylim(bottom=0.0)
            ax_d.set_ylabel("[%]")
            for pct in (-1.0, 1.0):
                ax_d.axhline(pct, color="0.6", lw=0.6, linestyle=":")
            for ax in (ax_f, ax_d):
                ax.axvline(at, color="0.6", lw=0.6, linestyle=":")
                ax.set_xlim(0.0, float(h[-1]))
                ax.grid(alpha=0.3)
                if row == len(mrs) - 1:
                    ax.set_xlabel("h/Rp [-]")
        _shared_legend(fig, axes.flat, ncols=2)
    return fig


def fig9_convergence(ds, at: float = 0.04):
    """The finite-strain difference at ``at`` and the largest sphere strain against dofs, and the fillet's effect.

    Panels: (a, b) the relative difference at ``at`` on each mesh against its
    dofs, one panel per Ep/Eb, a line per law (colour) and fillet radius
    (marker); (c) the largest |principal strain| in the sphere at ``at``
    (finite strain), which grows without bound at the sharp edge; (d) the
    linear force at ``at`` with a fillet over the sharp edge's, against the
    fillet radius (finest meshes).
    """
    import numpy as np
    from matplotlib import rc_context
    from matplotlib.figure import Figure

    ds = _fig9_cases(ds)
    markers = dict(zip(sorted(float(r) for r in ds["fillet_ratio"].values), "osD^v<>p"))
    mrs = ds["modulus_ratio"].values
    with rc_context(FONT):
        fig = Figure(figsize=(2 * PANEL_WIDTH_IN + 0.6, 2 * PANEL_HEIGHT_IN + LEGEND_HEIGHT_IN),
                     layout="constrained")
        axes = fig.subplots(2, 2, squeeze=False)
        panels = list(axes[0]) if len(mrs) > 1 else [axes[0][0]]
        if len(mrs) == 1:
            axes[0][1].axis("off")
        for ax, mr, letter in zip(panels, mrs, "ab"):
            for law in ds["law"].values:
                style = LAW_STYLES.get(str(law), {"color": "C2", "label": str(law)})
                for rho in ds["fillet_ratio"].values:
                    c = ds.sel(modulus_ratio=mr, law=law, fillet_ratio=rho)
                    rd = 100.0 * c["relative_difference_levels"].sel(overlap_ratio=at, method="nearest").values
                    if not np.any(np.isfinite(rd)):
                        continue
                    ax.plot(c["ndofs"].values, rd, color=style["color"], marker=markers[float(rho)], markersize=3,
                            lw=0.8, linestyle="-" if float(rho) > 0 else ":",
                            label=f"{style['label']}, fillet {float(rho):g} Rp")
            ax.set_xscale("log")
            ax.set_title(f"{letter})  Ep/Eb = {mr:g}, h/Rp = {at:g}", loc="left")
            ax.set_ylabel("Fn_nonlinear/Fn_linear - 1 [%]")
            ax.set_xlabel("degrees of freedom")
        ax = axes[1][0]
        for mr, color in zip(mrs, ("k", "0.55", "C4")):
            for rho in ds["fillet_ratio"].values:
                c = ds.sel(modulus_ratio=mr, fillet_ratio=rho).sel(law=ds["law"].values[0])
                if "max_strain_sphere_nonlinear" not in c:
                    continue
                ax.plot(c["ndofs"].values, 100.0 * c["max_strain_sphere_nonlinear"].values, color=color,
                        marker=markers[float(rho)], markersize=3, lw=0.8, linestyle="-" if float(rho) > 0 else ":",
                        label=f"Ep/Eb = {mr:g}, fillet {float(rho):g} Rp")
        ax.set_xscale("log")
        law_label = LAW_STYLES.get(str(ds["law"].values[0]), {}).get("label", "")
        ax.set_title(f"c)  largest sphere strain ({law_label})", loc="left")
        ax.set_ylabel("|principal strain| [%]")
        ax.set_xlabel("degrees of freedom")
        top = max((max(line.get_ydata()) for line in ax.lines if len(line.get_ydata())), default=1.0)
        if np.isfinite(top):
            ax.set_ylim(0.0, 1.7 * top)  # room for the legend above the curves
        ax.legend(frameon=False, fontsize=5.5, ncols=2, loc="upper center")
        ax = axes[1][1]
        for mr, color in zip(mrs, ("k", "0.55", "C4")):
            c = ds.sel(modulus_ratio=mr).isel(law=0, mesh_scale=-1)
            F = c["normal_force_linear_levels"].sel(overlap_ratio=at, method="nearest")
            radii = ds["fillet_ratio"].values
            if 0.0 in radii:
                ax.plot(radii, 100.0 * (F.values / float(F.sel(fillet_ratio=0.0)) - 1.0), color=color, marker="o",
                        markersize=3, label=f"Ep/Eb = {mr:g}")
        ax.set_title("d)  linear force, fillet vs sharp", loc="left")
        ax.set_xlabel("fillet radius / Rp [-]")
        ax.set_ylabel("change [%]")
        ax.legend(frameon=False)
        from matplotlib.ticker import NullFormatter

        for a in axes.flat:
            a.grid(alpha=0.3)
            if a.get_xscale() == "log":
                a.xaxis.set_minor_formatter(NullFormatter())
        _shared_legend(fig, panels, ncols=3)
    return fig
