"""The paper's figures, drawn from datasets alone.

Figures are built on :class:`matplotlib.figure.Figure` directly, never through
``pyplot``, so no interactive backend is ever touched (rasters use Agg).  Axis
labels come from the variables' CF attributes (``long_name``, ``units``).
"""

from __future__ import annotations

import math
import os
import string
from collections.abc import Iterable, Sequence

__all__ = ["STYLES", "FE_STYLES", "axis_label", "panel_grid", "fig6", "fig10", "fig11", "fig11_layer", "fig12",
           "accuracy_vs_cost", "unequal_pairs", "unequal_lateral", "stiffness_figure", "save"]

#: how each model is drawn, by the names of :data:`bondcontact.analytical.MODELS`.
STYLES: dict[str, dict] = {
    "pc": {"label": "parallel bond, Potyondy & Cundall (Eqs. 7-11)", "color": "C0", "linestyle": "--"},
    "pkn": {"label": "with interface layer (Eqs. 12-14)", "color": "C3", "linestyle": "-"},
    "unbonded": {"label": "unbonded spheres (Eq. 9)", "color": "0.25", "linestyle": ":"},
    "hertz": {"label": "Hertz, unbonded (reference, not in the paper)", "color": "C2", "linestyle": "-."},
    "neck": {"label": "neck constriction (reference, not in the paper)", "color": "C4", "linestyle": (0, (5, 1, 1, 1))},
}

#: how the FE results are drawn, by loaded-section condition
FE_STYLES: dict[str, dict] = {
    "free": {"label": "FE (axisymmetric), u_r free on loaded section", "color": "k", "linestyle": "-", "marker": "o",
             "markersize": 3},
    "clamped": {"label": "FE (axisymmetric), u_r clamped on loaded section", "color": "0.55", "linestyle": "-",
                "marker": "s", "markersize": 2.5},
}

PANEL_WIDTH_IN = 2.35   # three panels across a 7-inch two-column page
PANEL_HEIGHT_IN = 2.1
LEGEND_HEIGHT_IN = 0.6
NCOLS = 3
FONT = {"font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "legend.fontsize": 7.5}


def axis_label(da, name_attr: str = "long_name") -> str:
    """``"<name> [units]"`` from a DataArray's attributes (``units`` "1" shown as "[-]").

    ``name_attr="quantity"`` labels by the quantity alone, without the model
    that ``long_name`` also names (for axes shared by several models).
    """
    name = da.attrs.get(name_attr, da.name)
    units = da.attrs.get("units", "")
    return f"{name} [{'-' if units in ('1', '') else units}]"


def panel_grid(n: int, ncols: int = 3, **fig_kw):
    """A constrained-layout Figure with ``n`` panels, ``ncols`` across.

    Returns ``(fig, axes, spare)``: the ``n`` axes in reading order and the
    unused cells of the last row, blanked (a place for a legend).  With no
    spare cell the figure is taller by :data:`LEGEND_HEIGHT_IN` for a legend below.
    """
    from matplotlib.figure import Figure

    ncols = min(ncols, n)
    nrows = math.ceil(n / ncols)
    height = PANEL_HEIGHT_IN * nrows + (LEGEND_HEIGHT_IN if n % ncols == 0 else 0.0)
    fig = Figure(figsize=(PANEL_WIDTH_IN * ncols, height), layout="constrained", **fig_kw)
    cells = list(fig.subplots(nrows, ncols, squeeze=False).flat)
    for ax in cells[n:]:
        ax.axis("off")
    return fig, cells[:n], cells[n:]


def _legend(fig, axes, spare) -> None:
    """One legend for the figure: in a blank cell if there is one, else below the panels."""
    handles, labels = axes[0].get_legend_handles_labels()
    if spare:
        spare[0].legend(handles, labels, loc="center", frameon=False)
    else:
        fig.legend(handles, labels, loc="outside lower center", frameon=False)


def fig6(ds, models: Sequence[str] = ("pc", "pkn", "unbonded"), quantity: str = "force_paper"):
    """Fig. 6: force against ``Rb/Rp``, one panel per ``Ep/Eb``, one line per model.

    ``ds`` needs the coordinates ``modulus_ratio`` and ``bond_radius_ratio``
    and the variables ``<quantity>_<model>`` (as written by
    :func:`bondcontact.output.dataset.analytical_dataset`).
    """
    from matplotlib import rc_context

    ratios = ds["modulus_ratio"].values
    x = ds["bond_radius_ratio"]
    with rc_context(FONT):
        fig, axes, spare = panel_grid(len(ratios), NCOLS)
        y_label = axis_label(ds[f"{quantity}_{models[0]}"], name_attr="quantity")
        for i, (letter, ratio, ax) in enumerate(zip(string.ascii_lowercase, ratios, axes)):
            for model in models:
                ax.plot(x, ds[f"{quantity}_{model}"].sel(modulus_ratio=ratio), **STYLES[model])
            ax.set_title(f"{letter})  Ep/Eb = {ratio:g}", loc="left")
            ax.set_xlim(0.0, 1.0)
            ax.set_ylim(bottom=0.0)
            ax.grid(alpha=0.3)
            ax.set_xlabel(axis_label(x))
            if i % NCOLS == 0:
                ax.set_ylabel(y_label)
        _legend(fig, axes, spare)
    return fig


def fig10(fe, modulus_ratio: float = 2.0, bond_radius_ratios: Sequence[float] = (0.2, 0.6, 1.0),
          models: Sequence[str] = ("pc", "pkn"), quantity: str = "force_paper"):
    """Fig. 10: force against overlap ``h/Rp`` at one ``Ep/Eb``, a panel per ``Rb/Rp``: FE against the models.

    Every model here is linear in ``h`` (the FE model too: small strain), so each
    curve is its force at the dataset's overlap scaled by ``h``; the FE dataset
    ``fe`` (:func:`bondcontact.studies.sweep.merge`) carries the analytical values at the
    same points.
    """
    import numpy as np
    from matplotlib import rc_context

    h_max = float(fe["overlap_ratio"])
    h = np.linspace(0.0, h_max, 11)
    at = fe.sel(modulus_ratio=modulus_ratio)
    with rc_context(FONT):
        fig, axes, spare = panel_grid(len(bond_radius_ratios), NCOLS)
        y_label = axis_label(fe[f"{quantity}_fe"], name_attr="quantity")
        for i, (letter, lam, ax) in enumerate(zip(string.ascii_lowercase, bond_radius_ratios, axes)):
            point = at.sel(bond_radius_ratio=lam)
            for section in at["loaded_section"].values:
                ax.plot(h, float(point[f"{quantity}_fe"].sel(loaded_section=section)) * h / h_max,
                        **FE_STYLES[str(section)])
            first = point.isel(loaded_section=0)
            for model in models:
                ax.plot(h, float(first[f"{quantity}_{model}"]) * h / h_max, **{**STYLES[model], "linestyle": "--"})
            ax.set_title(f"{letter})  Rb/Rp = {lam:g},  Ep/Eb = {modulus_ratio:g}", loc="left")
            ax.set_xlim(0.0, h_max)
            ax.set_ylim(bottom=0.0)
            ax.grid(alpha=0.3)
            ax.set_xlabel("overlap h/Rp [-]")
            if i % NCOLS == 0:
                ax.set_ylabel(y_label)
        _legend(fig, axes, spare)
    return fig


def fig11(fields: Sequence):
    """Fig. 11: u_z [mm] on the meridian section for each dataset of :func:`bondcontact.studies.fields.meridian_field`.

    Both spheres are shown: the half model is mirrored about the axis (u_z even
    in r) and about the gap's mid-plane (u_z odd in z).  The thin black lines
    mark the interface layer |z| <= Lc/2, r <= Rb.
    """
    import numpy as np
    from matplotlib import rc_context

    mm = 1e3
    vmax = max(float(np.nanmax(np.abs(ds["uz"]))) for ds in fields) * mm
    levels = np.linspace(-vmax, vmax, 21)
    with rc_context(FONT):
        fig, axes, _ = panel_grid(len(fields), NCOLS)
        for letter, ds, ax in zip(string.ascii_lowercase, fields, axes):
            r, z = ds["r"].values * mm, ds["z"].values * mm
            uz = ds["uz"].values * mm
            R = np.concatenate([-r[::-1], r[1:]])
            Z = np.concatenate([-z[::-1], z[1:]])
            U = np.concatenate([uz[::-1], uz[1:]], axis=0)          # even in r
            U = np.concatenate([-U[:, ::-1], U[:, 1:]], axis=1)     # odd in z
            filled = ax.contourf(R, Z, U.T, levels=levels, cmap="RdBu_r", extend="both")
            rb, lc = ds.attrs["bond_radius_ratio"] * r[-1], ds.attrs["gap_ratio"] * r[-1]
            ax.plot([-rb, -rb, None, rb, rb, None, -rb, rb, None, -rb, rb],
                    [-lc / 2, lc / 2, None, -lc / 2, lc / 2, None, lc / 2, lc / 2, None, -lc / 2, -lc / 2],
                    color="k", lw=0.5)
            ax.set_aspect("equal")
            ax.set_title(f"{letter})  Rb/Rp = {ds.attrs['bond_radius_ratio']:g}", loc="left")
            ax.set_xlabel("x [mm]")
            ax.set_ylabel("z [mm]")
        fig.colorbar(filled, ax=axes, location="bottom", shrink=0.6,
                     label=f"directional deformation u_z [mm]  (Ep/Eb = {fields[0].attrs['modulus_ratio']:g}, "
                           f"Rp = {fields[0].attrs['particle_radius'] * mm:g} mm)")
    return fig


def fig11_layer(fields: Sequence):
    """u_z along the face z = Lc/2 of the interface layer, over u: flat if the layer deforms uniformly."""
    from matplotlib import rc_context
    from matplotlib.figure import Figure

    with rc_context(FONT):
        fig = Figure(figsize=(2 * PANEL_WIDTH_IN, 1.2 * PANEL_HEIGHT_IN), layout="constrained")
        ax = fig.subplots()
        for ds in fields:
            u = ds.attrs["loaded_section_displacement_m"]
            rb = ds.attrs["bond_radius_ratio"] * ds.attrs["particle_radius"]
            ax.plot(ds["r_layer"] / rb, ds["uz_layer_face"] / u,
                    label=f"Rb/Rp = {ds.attrs['bond_radius_ratio']:g}, spread {100 * ds.attrs['layer_uz_spread']:.0f} %")
        ax.set_title("u_z on the interface layer's face z = Lc/2", loc="left")
        ax.set_xlabel("r/Rb [-]")
        ax.set_ylabel("u_z / u [-]")
        ax.set_xlim(0.0, 1.0)
        ax.grid(alpha=0.3)
        ax.legend(frameon=False, loc="center left", bbox_to_anchor=(1.0, 0.5))
    return fig


def fig12(analytical, fe, modulus_ratios: Sequence[float] = (2.0, 5.0), models: Sequence[str] = ("pc", "pkn"),
          quantity: str = "force_paper"):
    """Fig. 12: force against ``Rb/Rp``, a panel per ``Ep/Eb``: models dashed, FE solid, unbonded dotted.

    Panels are drawn for the ``modulus_ratios`` the FE dataset holds.
    """
    from matplotlib import rc_context

    modulus_ratios = [r for r in modulus_ratios if r in fe["modulus_ratio"]] or list(fe["modulus_ratio"].values[:2])
    with rc_context(FONT):
        fig, axes, spare = panel_grid(len(modulus_ratios), 2)
        y_label = axis_label(fe[f"{quantity}_fe"], name_attr="quantity")
        for i, (letter, ratio, ax) in enumerate(zip(string.ascii_lowercase, modulus_ratios, axes)):
            at = fe.sel(modulus_ratio=ratio)
            # smooth analytical curves from the analytical grid; the FE points' own values if it lacks this Ep/Eb
            an = analytical.sel(modulus_ratio=ratio) if ratio in analytical["modulus_ratio"] else \
                at.isel(loaded_section=0)
            x = an["bond_radius_ratio"]
            for model in models:
                ax.plot(x, an[f"{quantity}_{model}"], **{**STYLES[model], "linestyle": "--"})
            ax.plot(x, an[f"{quantity}_unbonded"], **STYLES["unbonded"])
            for section in at["loaded_section"].values:
                ax.plot(at["bond_radius_ratio"], at[f"{quantity}_fe"].sel(loaded_section=section),
                        **FE_STYLES[str(section)])
            ax.set_title(f"{letter})  Ep/Eb = {ratio:g}", loc="left")
            ax.set_xlim(0.0, 1.0)
            ax.set_ylim(bottom=0.0)
            ax.grid(alpha=0.3)
            ax.set_xlabel(axis_label(fe["bond_radius_ratio"]))
            if i == 0:
                ax.set_ylabel(y_label)
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", frameon=False, ncols=1)
    return fig


def accuracy_vs_cost(rows: Sequence[dict]):
    """Relative error of the force against wall time and against dofs (log-log), a line per model and element.

    ``rows`` are the level rows of :func:`bondcontact.studies.accuracy.study` (e.g. read
    back from ``accuracy_vs_cost.csv``); one line style per case, the paper's
    mesh recipe as stars.
    """
    from matplotlib.ticker import NullFormatter
    from matplotlib import rc_context

    colors = {("axisymmetric", 1): "C0", ("axisymmetric", 2): "C1", ("3d", 1): "C2", ("3d", 2): "C3"}
    cases = sorted({(float(r["bond_radius_ratio"]), float(r["modulus_ratio"])) for r in rows})
    styles = ["-", "--", ":", "-."]
    with rc_context(FONT):
        fig, axes, _ = panel_grid(2, 2)
        for ax, xkey, xlabel in zip(axes, ("wall_time_s", "ndofs"), ("wall time per level [s]", "dofs [-]")):
            for (model, order), color in colors.items():
                for case, ls in zip(cases, styles):
                    ladder = [r for r in rows if (r["model"], int(r["element_order"])) == (model, order)
                              and (float(r["bond_radius_ratio"]), float(r["modulus_ratio"])) == case
                              and r["recipe"] == "graded" and float(r["rel_error"]) > 0]
                    if ladder:
                        ax.loglog([float(r[xkey]) for r in ladder], [float(r["rel_error"]) for r in ladder],
                                  color=color, linestyle=ls, marker="o", markersize=3,
                                  label=f"{model} P{order}, Rb/Rp = {case[0]:g}, Ep/Eb = {case[1]:g}")
                    paper = [r for r in rows if (r["model"], int(r["element_order"])) == (model, order)
                             and (float(r["bond_radius_ratio"]), float(r["modulus_ratio"])) == case
                             and r["recipe"] == "paper" and float(r["rel_error"]) > 0]
                    for r in paper:
                        ax.loglog(float(r[xkey]), float(r["rel_error"]), marker="*", markersize=8, color=color,
                                  linestyle="none", label=f"{model} P{order}, paper's mesh, Rb/Rp = {case[0]:g}")
            for target in (1e-2, 1e-3, 1e-4):
                ax.axhline(target, color="0.7", lw=0.5)
            ax.set_xlabel(xlabel)
            ax.set_ylabel("relative error of the force [-]")
            ax.grid(alpha=0.3, which="both")
            ax.xaxis.set_minor_formatter(NullFormatter())  # no crowded minor labels under a decade
        axes[0].set_title("a)  error against cost", loc="left")
        axes[1].set_title("b)  error against dofs", loc="left")
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", frameon=False, ncols=2, fontsize=6.5)
    return fig


def stiffness_figure(ds, load: str):
    """One load's FE stiffness against Rb/Rp, a panel per Ep/Eb, with every DEM code's bond formula (log scale).

    ``ds`` is the stiffness dataset (:func:`bondcontact.studies.stiffness.stiffness_batch`): the FE points of
    both section conditions (torsion and shear: the same solve) and the formulas at the same Rb/Rp
    (``<k>_formula_normalised``, one line per ``code``, labelled by ``code_title``; which E and L each
    takes, ``code_basis``, is for the caption and the table).
    """
    from matplotlib import rc_context

    # the dataset says which variable is the load's (attribute ``load``)
    name = next(str(v)[: -len("_normalised")] for v, da in ds.data_vars.items()
                if da.attrs.get("load") == load and str(v).endswith("_normalised") and "formula" not in str(v))
    norm = "Ep Rp" if load in ("normal", "shear") else "Ep Rp^3"
    ratios = ds["modulus_ratio"].values
    codes = [str(c) for c in ds["code"].values]
    colors = {code: f"C{i}" for i, code in enumerate(codes)}
    dashes = ["--", "-.", (0, (1, 1)), (0, (5, 1, 1, 1)), (0, (3, 1, 1, 1, 1, 1)), ":", (0, (7, 2))]
    with rc_context(FONT):
        n = len(ratios)
        fig, cells, _ = panel_grid(n + n % 2, 2)  # an odd count leaves a cell for the legend
        axes, spare = cells[:n], cells[n:]
        for ax in spare:
            ax.axis("off")
        for i, (letter, ratio, ax) in enumerate(zip(string.ascii_lowercase, ratios, axes)):
            for k, code in enumerate(codes):
                title = ds["code_title"].sel(code=code).item().split(" (")[0].split(" / ")[0][:34]
                ax.semilogy(ds["bond_radius_ratio"], ds[f"{name}_formula_normalised"].sel(modulus_ratio=ratio,
                                                                                          code=code),
                            color=colors[code], linestyle=dashes[k % len(dashes)], label=f"{code}: {title}")
            for section in ds["loaded_section"].values:
                style = {**FE_STYLES[str(section)], "label": f"FE (axisymmetric), section {section}"}
                ax.semilogy(ds["bond_radius_ratio"], ds[f"{name}_normalised"].sel(modulus_ratio=ratio,
                                                                                  loaded_section=section), **style)
            ax.set_title(f"{letter})  {load}, Ep/Eb = {ratio:g}", loc="left")
            ax.set_xlim(0.0, 1.0)
            ax.grid(alpha=0.3, which="both")
            ax.set_xlabel(axis_label(ds["bond_radius_ratio"]))
            if i % 2 == 0:
                ax.set_ylabel(f"{name} / ({norm}) [-]")
        handles, labels = axes[0].get_legend_handles_labels()
        if spare:
            spare[0].legend(handles, labels, loc="center", frameon=False)
        else:
            fig.legend(handles, labels, loc="outside lower center", frameon=False, ncols=2)
    return fig


def unequal_pairs(ds, model: str = "pkn"):
    """Unequal pairs: kn/(Ei Ri) against lambda (top) and relative to the equal pair (bottom), a column per Ei/Ej.

    ``ds`` is :func:`bondcontact.studies.unequal.merge`'s.  A colour per Rj/Ri:
    FE solid with markers, the paper's ``model`` (Eqs. 12-14 by default) for the
    same pair dashed.  The bottom row divides each by its own value for the
    equal pair (Rj = Ri, Ej = Ei) at the same lambda: how the unequal-sphere
    rules (Eqs. 4, 10, 12) move the stiffness, whatever the equal pair's error.
    """
    from matplotlib import rc_context

    eps = sorted(ds["partner_modulus_ratio"].values, reverse=True)
    has_equal = 1.0 in ds["partner_radius_ratio"].values and 1.0 in ds["partner_modulus_ratio"].values
    rows = 2 if has_equal else 1
    with rc_context(FONT):
        fig, axes, _ = panel_grid(rows * len(eps), len(eps))
        for col, e in enumerate(eps):
            top = axes[col]
            for k, rho in enumerate(ds["partner_radius_ratio"].values):
                at = ds.sel(partner_radius_ratio=rho, partner_modulus_ratio=e)
                color = f"C{k}"
                x = at["bond_radius_ratio"]
                top.plot(x, at["stiffness_normalised_fe"], color=color, marker="o", markersize=3,
                         label=f"FE, Rj/Ri = {rho:g}")
                top.plot(x, at[f"stiffness_normalised_{model}"], color=color, linestyle="--",
                         label=f"Eqs. 12-14, Rj/Ri = {rho:g}" if model == "pkn" else f"{model}, Rj/Ri = {rho:g}")
                if has_equal:
                    ref = ds.sel(partner_radius_ratio=1.0, partner_modulus_ratio=1.0)
                    bottom = axes[len(eps) + col]
                    bottom.plot(x, at["stiffness_fe"] / ref["stiffness_fe"], color=color, marker="o", markersize=3)
                    bottom.plot(x, at[f"stiffness_{model}"] / ref[f"stiffness_{model}"], color=color,
                                linestyle="--")
            top.set_title(f"{string.ascii_lowercase[col]})  Ei/Ej = {1 / e:g}, Ei/Eb = {float(ds['modulus_ratio']):g}",
                          loc="left")
            top.set_ylabel("kn/(Ei Ri) [-]")
            top.set_ylim(bottom=0.0)
            panels = [top]
            if has_equal:
                bottom = axes[len(eps) + col]
                bottom.set_title(f"{string.ascii_lowercase[len(eps) + col]})  relative to the equal pair", loc="left")
                bottom.set_ylabel("kn / kn(equal pair) [-]")
                panels.append(bottom)
            for ax in panels:
                ax.set_xlim(0.0, 1.0)
                ax.grid(alpha=0.3)
                ax.set_xlabel("lambda = Rb/min(Ri, Rj) [-]")
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", frameon=False, ncols=2)
    return fig


def unequal_lateral(ds):
    """Unequal pairs, the lateral loads: kt, kb, ks (a row each, those in ``ds``) against lambda, a column per Ei/Ej.

    ``ds`` is :func:`bondcontact.studies.unequal.merge`'s with lateral loads.  A colour per Rj/Ri (FE only: the
    paper has no equation for these loads); each stiffness over the equal pair's (Rj = Ri, Ej = Ei) at the same
    lambda when the equal pair is in ``ds``, else normalised by Ei and powers of Ri.
    """
    from matplotlib import rc_context

    names = [n for n in ("kt", "kb", "ks") if f"{n}_fe" in ds]
    if not names:
        raise ValueError("the dataset has no lateral load (kt_fe, kb_fe, ks_fe); set unequal/loads")
    eps = sorted(ds["partner_modulus_ratio"].values, reverse=True)
    has_equal = 1.0 in ds["partner_radius_ratio"].values and 1.0 in ds["partner_modulus_ratio"].values
    with rc_context(FONT):
        fig, axes, _ = panel_grid(len(names) * len(eps), len(eps))
        for row, name in enumerate(names):
            for col, e in enumerate(eps):
                ax = axes[row * len(eps) + col]
                for k, rho in enumerate(ds["partner_radius_ratio"].values):
                    at = ds.sel(partner_radius_ratio=rho, partner_modulus_ratio=e)
                    y = at[f"{name}_fe"] / ds[f"{name}_fe"].sel(partner_radius_ratio=1.0, partner_modulus_ratio=1.0) \
                        if has_equal else at[f"{name}_normalised_fe"]
                    ax.plot(at["bond_radius_ratio"], y, color=f"C{k}", marker="o", markersize=3,
                            label=f"FE, Rj/Ri = {rho:g}")
                ax.set_title(f"{string.ascii_lowercase[row * len(eps) + col]})  {name}, Ei/Ej = {1 / e:g}, "
                             f"Ei/Eb = {float(ds['modulus_ratio']):g}", loc="left")
                ax.set_ylabel(f"{name} / {name}(equal pair) [-]" if has_equal
                              else axis_label(ds[f"{name}_normalised_fe"]))
                ax.set_xlim(0.0, 1.0)
                ax.grid(alpha=0.3)
                ax.set_xlabel("lambda = Rb/min(Ri, Rj) [-]")
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", frameon=False, ncols=2)
    return fig


def save(fig, paths: Iterable[str | os.PathLike], dpi: int = 300) -> None:
    """Write ``fig`` to each path, the format taken from its suffix (pdf, png, svg), cropped to what is drawn."""
    for path in paths:
        os.makedirs(os.path.dirname(os.fspath(path)) or ".", exist_ok=True)
        # bbox "tight": a legend wider than the panels (outside lower center) is kept whole, not clipped
        fig.savefig(path, dpi=dpi, bbox_inches="tight", pad_inches=0.03)
