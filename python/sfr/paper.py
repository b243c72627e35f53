"""The paper's figures and numbers, reproduced (Kamrin & Bazant 2007, §IV–V).

``write_figures(outdir)`` writes PNG files (dpi 120) and ``paper_numbers.json``;
``python -m sfr.paper OUTDIR`` does the same from the command line.

Every profile uses the default matching of theory §5 (the paper's figures): amplitude and
rigid motion fixed on ``u*``, convolution with the uniform disk of diameter ``L_s`` and
the walls' rigid velocity beyond them, profiles normalised by the convolved value at the
moving wall. Heap and inclined plane: ``u = u*`` (no convolution at a free surface).

Figures (file — paper figure):

- ``couette_radii.png`` — Fig. couetteSFR(b): normalised Couette profiles for
  ``r_w = 15, 25, 50, 100 d``, ``L_s = 3 d``, ``phi = 30°``.
- ``couette_annular.png`` — Fig. annular (without the experimental points):
  ``r_w = 80 d``, ``L_s = 3`` (dashed) and ``5`` (solid), linear and semilog.
- ``frictionband.png`` — Fig. frictionband: half-width vs ``phi`` 20–50° (``L_s = 3``,
  ``r_w = 80 d``).
- ``widthdrag.png`` — Fig. widthdrag: plate-drag half-width vs ``q0`` (``L_s = 5``).
- ``plate_drag.png`` — Fig. drag(b) (theory curves): ``L_s = 3`` (dashed), ``5`` (solid)
  at ``q0 = 380 d`` (the Tsai–Gollub loading the paper quotes).
- ``sfrbag.png`` — Fig. sfrbag: inclined plane, SFR only (``L_s = 4``), Bagnold:SFR 3:1,
  Bagnold only.
- ``composite.png`` — §V: excess shear stress and composite profiles with a boosted wall
  shear (Couette ``r_w = 40 d``, ``L_s = 3``, ``Delta tau = tau_w/10``, ``beta = 1`` in
  units of ``p_w``; plate ``q0 = 10 d``, ``L_s = 5``, ``Delta tau = tau_0/10``,
  ``beta = 0.5``). Illustrative: the paper gives no values of ``beta``.
- ``silo_kinematic.png`` — §IV.A: silo profiles against the Kinematic Model with
  ``b = L_s/2`` (the existing :class:`sfr.Silo`).

Beyond the paper (general geometries, §II.A discontinuities; the paper computes none):

- ``rough_silo_shocks.png`` — finite silo with fully rough walls (``phi_w = phi = 30°``):
  marched stress with its jump cells, drift, velocity.
- ``shock_strip.png`` — a heavy strip whose stress field carries a Lax shock (traction
  continuous), with the SFR flow draining through it: the velocity is smooth across.
- ``hopper.png`` — wedge hopper (``theta_w = 15°``, ``phi_w = 20°``) on the marched stress.
- ``vessels_3d.png`` — axisymmetric vessels (theory §9): a rough cylindrical silo and a
  conical hopper (speed in the meridional plane, mirrored about the axis), the centreline
  speeds, and the cylinder's wall normal stress against depth with Janssen's asymptote.
"""

from __future__ import annotations

import contextvars
import json
import math
import sys
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .kinematic import kinematic_velocity
from .shear import Couette, Heap, InclinedPlane, PlanarShear, PlateDrag, RapidHeap, heap_decay_length
from .silo import Silo

__all__ = ["write_figures", "paper_numbers", "main"]

DPI = 300


def _plt() -> Any:
    from .plot import _pyplot

    return _pyplot()


#: The formats :func:`write_figures` writes besides PNG (set by its ``formats``).
_FORMATS: contextvars.ContextVar[tuple[str, ...]] = contextvars.ContextVar("sfr_figure_formats", default=("png",))


def _save(fig: Any, path: Path) -> Path:
    """Writes a paper figure: ``path`` (PNG at :data:`DPI`) and the same figure in every
    other format of :data:`_FORMATS`; returns the PNG's path."""
    from .plot import save_figure

    fig.tight_layout()
    for fmt in _FORMATS.get():
        save_figure(fig, path.with_suffix(f".{fmt}"), dpi=DPI)
    _plt().close(fig)
    return path


def couette_radii(out: Path) -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(4.8, 3.6))
    for rw in (15, 25, 50, 100):
        r = Couette(r_w=rw, spot_size=3.0).solve()
        ax.plot(r.s, r.u_norm, label=f"r_w = {rw} d (w½ = {r.half_width:.2f} d)")
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("distance from inner wall r - r_w (d)")
    ax.set_ylabel("u / u(r_w)")
    ax.set_title("Couette, L_s = 3 d, phi = 30°", fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, out / "couette_radii.png")


def couette_annular(out: Path) -> Path:
    plt = _plt()
    fig, axs = plt.subplots(1, 2, figsize=(8.4, 3.5))
    for ls, style in ((3.0, "--"), (5.0, "-")):
        r = Couette(r_w=80.0, spot_size=ls).solve()
        for ax in axs:
            ax.plot(r.s, r.u_norm, style, color="k", label=f"L_s = {ls:g} d")
    axs[0].set_xlim(0, 12)
    axs[0].set_ylim(0, 1.02)
    axs[1].set_yscale("log")
    axs[1].set_xlim(0, 20)
    axs[1].set_ylim(1e-4, 1.2)
    for ax in axs:
        ax.set_xlabel("(r - r_w) / d")
        ax.set_ylabel("u / u(r_w)")
        ax.legend(fontsize=8)
    fig.suptitle("Annular Couette, r_w = 80 d, phi = 30° (linear, semilog)", fontsize=10)
    return _save(fig, out / "couette_annular.png")


def frictionband(out: Path, data: dict[str, Any]) -> Path:
    plt = _plt()
    phis = np.arange(20.0, 50.01, 2.5)
    hw = np.array([Couette(phi=p, r_w=80.0, spot_size=3.0).solve().half_width for p in phis])
    data["couette_half_width_vs_phi"] = {"phi": phis.tolist(), "half_width": hw.round(5).tolist()}
    fig, ax = plt.subplots(figsize=(4.6, 3.4))
    ax.plot(phis, hw, "o-", color="k", ms=4)
    ax.axvspan(20, 30, color="0.9", label="spherical grains 20–30°")
    ax.set_xlabel("friction angle phi (°)")
    ax.set_ylabel("shear-band half-width (d)")
    ax.set_ylim(0, max(hw) * 1.15)
    ax.set_title("Couette, L_s = 3 d, r_w = 80 d", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, out / "frictionband.png")


def widthdrag(out: Path, data: dict[str, Any]) -> Path:
    plt = _plt()
    q0 = np.geomspace(0.1, 1000.0, 25)
    hw = np.array([PlateDrag(q0=q, spot_size=5.0).solve().half_width for q in q0])
    data["plate_half_width_vs_q0"] = {"q0": q0.round(5).tolist(), "half_width": hw.round(5).tolist()}
    fig, ax = plt.subplots(figsize=(4.6, 3.4))
    ax.semilogx(q0, hw, "o-", color="k", ms=3)
    ax.set_xlabel("q0 = p(y=0) / f_g (d)")
    ax.set_ylabel("shear-band half-width (d)")
    ax.set_title("Plate dragging, L_s = 5 d, phi = 30°", fontsize=10)
    return _save(fig, out / "widthdrag.png")


def plate_drag(out: Path) -> Path:
    plt = _plt()
    fig, axs = plt.subplots(1, 2, figsize=(8.4, 3.5))
    for ls, style in ((3.0, "--"), (5.0, "-")):
        r = PlateDrag(q0=380.0, spot_size=ls, depth=60.0).solve()
        for ax in axs:
            ax.plot(r.u_norm, r.depth, style, color="k", label=f"L_s = {ls:g} d")
    axs[0].set_ylim(12, 0)
    axs[0].set_xlim(0, 1.02)
    axs[1].set_xscale("log")
    axs[1].set_xlim(1e-4, 1.2)
    axs[1].set_ylim(25, 0)
    for ax in axs:
        ax.set_xlabel("u / u(plate)")
        ax.set_ylabel("depth below plate (d)")
        ax.legend(fontsize=8)
    fig.suptitle("Plate dragging, q0 = 380 d, phi = 30° (linear, semilog)", fontsize=10)
    return _save(fig, out / "plate_drag.png")


def sfrbag(out: Path, data: dict[str, Any]) -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(4.6, 3.8))
    h = 20.0
    labels = {0.0: "SFR only (L_s = 4 d)", 0.75: "Bagnold : SFR = 3 : 1", 1.0: "Bagnold only"}
    curv = {}
    for f, style in ((0.0, "-"), (0.75, "--"), (1.0, ":")):
        r = InclinedPlane(spot_size=4.0, height=h, bagnold_fraction=f).solve()
        curv[labels[f]] = round(r.curvature, 4)
        ax.plot(r.u, h - r.depth, style, color="k", label=f"{labels[f]}, curvature {r.curvature:+.2f}")
    data["inclined_plane_curvature"] = curv
    ax.set_xlabel("u / u(surface)")
    ax.set_ylabel("height above the base (d)")
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, h)
    ax.set_title("Rough inclined plane, h = 20 d, phi = 30°", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    return _save(fig, out / "sfrbag.png")


def rapid_heap(out: Path, data: dict[str, Any]) -> Path:
    """The rapid heap (Fig. admissiheap): the Bagnold surface layer over the SFR creep,
    linear and log scales; the creep tail keeps the slow heap's decay length."""
    plt = _plt()
    fig, axs = plt.subplots(1, 2, figsize=(8.4, 3.6))
    lam = {}
    for f, style in ((0.0, ":"), (0.75, "--"), (0.95, "-")):
        r = RapidHeap(layer=6.0, bagnold_fraction=f).solve()
        lam[f"f={f}"] = round(r.tail_decay_length, 5)
        for ax in axs:
            ax.plot(r.u, r.depth, style, color="k", label=rf"$f$ = {f}: tail $\lambda$ = {r.tail_decay_length:.2f} d")
    data["rapid_heap_tail_decay_length"] = lam
    for ax in axs:
        ax.axhspan(0, r.layer, color="0.9", zorder=0)
        ax.set_ylim(r.depth[-1] - 6, 0)
        ax.set_ylabel(r"depth $\zeta$ (d)")
    axs[0].set_xlabel(r"$u/u(0)$")
    axs[0].set_xlim(0, 1.02)
    axs[0].text(0.03, 0.5 * r.layer, "Bagnold surface layer", fontsize=8, va="center")
    axs[1].set_xscale("log")
    axs[1].set_xlim(1e-4, 1.2)
    axs[1].set_xlabel(r"$u/u(0)$ (log)")
    axs[1].legend(fontsize=7, loc="center right")
    fig.suptitle(rf"Rapid heap: layer 6 d, tilt 2°, $L_s$ = 3 d, $\phi$ = 30° (creep: slow-heap $\lambda$ = "
                 rf"{r.decay_length:.2f} d)", fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "rapid_heap.png")


def flow_rules(out: Path, data: dict[str, Any]) -> Path:
    """The classical rules on the SFR's stress (theory §18): the silo's two channels
    (coaxial, double shearing; active state) and, in a 20° wedge on Jenike's radial
    stress, the coaxial and double-shearing radial velocities against the SFR's."""
    from . import flow_rules as fr

    plt = _plt()
    fig, axs = plt.subplots(1, 3, figsize=(11.0, 3.6))
    for ax, rule in zip(axs[:2], (fr.FlowRule.COAXIAL, fr.FlowRule.DOUBLE_SHEARING)):
        r = fr.silo_channels(rule, 30.0, "active", width=40, height=30, orifice=4, cell=0.25)
        r.plot(ax=ax)
        neg = float(r.edge_power.min())
        ax.set_title(f"{rule.value}, active silo, phi = 30°\nchannels at {r.angles[0]:.0f}°, "
                     f"{r.angles[1]:.0f}°; edge P/p {neg:+.3f}", fontsize=8)
        data[f"silo_channels_{rule.value}_edge_power"] = round(neg, 6)
    ax = axs[2]
    tw = 20.0
    flow, ya = fr.sfr_radial_flow(theta_w=tw)
    th, ur, ut = fr.arc_profile(flow, ya, 20.0 - ya, tw)
    ax.plot(np.degrees(th), ur / ur[0], "-", color="k", label="SFR on the radial stress (20 d above the orifice)")
    for rule, style in ((fr.FlowRule.COAXIAL, "--"), (fr.FlowRule.DOUBLE_SHEARING, ":")):
        rv = fr.radial_velocity(rule, 30.0, 20.0, tw)
        ax.plot(np.degrees(rv.theta), rv.h, style, color="k",
                label=f"{rule.value} radial velocity" + (" (Jenike)" if rule is fr.FlowRule.COAXIAL else ""))
        data[f"radial_velocity_{rule.value}_wall_ratio"] = round(rv.wall_ratio, 6)
    data["sfr_radial_wall_ratio"] = round(float(ur[-1] / ur[0]), 6)
    ax.set_xlim(0, tw)
    ax.set_xlabel("theta (°, from the vertical)")
    ax.set_ylabel("u_r / u_r(centreline)")
    ax.set_title(f"wedge theta_w = {tw:g}°, phi = 30°, phi_w = 20°\non the converging-flow radial stress", fontsize=8)
    ax.legend(fontsize=7, loc="lower left")
    return _save(fig, out / "flow_rules.png")


def admissibility(out: Path, data: dict[str, Any]) -> Path:
    """Slip lines under a load approaching admissibility (Fig. slipload, theory §19): the
    flatter slip-line family under a dragged plate for three loads, and the misalignment
    with the horizontal shear planes against depth (plate, Couette, and the admissible
    heap / planar shear at 0)."""
    from . import admissibility as adm

    plt = _plt()
    fig, axs = plt.subplots(1, 3, figsize=(13.0, 3.8), gridspec_kw={"width_ratios": [1.0, 1.0, 1.2]})
    # planar shear (the paper's Fig. admissi): the uniform yield state psi = -eps from the
    # plates, both families straight, one along the plates (admissible)
    gap, eps = 10.0, math.radians(30.0)
    ax = axs[0]
    zeta = np.linspace(0.0, gap, 201)
    steep = adm.slip_lines_1d(zeta, np.full_like(zeta, -eps), 30.0, np.arange(-30.0, 31.0, 3.0), family=-1)
    for x in steep:
        ax.plot(x, gap - zeta, color="0.6", lw=0.8)
    for y in np.arange(0.0, gap + 0.01, 1.0):
        ax.plot([-10, 10], [y, y], color="k", lw=2.0 if y in (0.0, gap) else 0.8)
    a = adm.admissibility(PlanarShear(gap=gap, cell=0.05).solve())
    ax.set_xlim(-10, 10)
    ax.set_ylim(-0.5, gap + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (d)")
    ax.set_ylabel("y (d)")
    ax.set_title(f"planar shear between rough plates: one family along them\n(misalignment "
                 f"{math.degrees(float(a.misalignment.max())):.0f}° throughout: admissible)", fontsize=9)
    ax = axs[1]
    for q0, color in ((10.0, "0.6"), (100.0, "0.35"), (1000.0, "k")):
        r = PlateDrag(q0=q0, depth=20.0).solve()
        xs = adm.slip_lines_1d(r.depth, r.psi, 30.0, np.arange(-60.0, 21.0, 6.0), family=1)
        xs = xs - (xs[:, -1:] - np.arange(-60.0, 21.0, 6.0)[:, None])  # through (x0, -20): from the bed up
        for k, x in enumerate(xs):
            ax.plot(x, -r.depth, color=color, lw=0.8, label=f"q0 = {q0:g} d" if k == 0 else None)
        a = adm.admissibility(r)
        data[f"plate_admissible_depth_q0_{q0:g}"] = round(a.admissible_depth, 6)
        axs[2].plot(a.s, np.degrees(a.misalignment), color=color, label=f"plate drag, q0 = {q0:g} d "
                    f"(admissible to {a.admissible_depth:.2f} d)")
    ax.set_xlim(-20, 20)
    ax.set_ylim(-20, 0)
    ax.set_aspect("equal")
    ax.set_xlabel("x (d)")
    ax.set_ylabel("y (d, below the plate)")
    ax.set_title("slip lines along the plate, phi = 30°", fontsize=9)
    ax.legend(fontsize=7, loc="upper right", frameon=True)
    c = adm.admissibility(Couette().solve())
    axs[2].plot(c.s, np.degrees(c.misalignment), "--", color="k", label="Couette (circles), r_w = 80 d")
    axs[2].axhline(0.0, color="C0", lw=2, label="planar shear, inclined plane, heap: 0")
    axs[2].axhline(math.degrees(c.tolerance), color="0.5", ls=":", lw=0.8, label="tolerance 5°")
    axs[2].set_xlim(0, 20)
    axs[2].set_ylim(-2, 62)
    axs[2].set_xlabel("distance from the moving boundary (d)")
    axs[2].set_ylabel("misalignment of the nearer slip line (°)")
    axs[2].set_title("slip-line admissibility: misalignment with the shear planes", fontsize=9)
    axs[2].legend(fontsize=6.5, loc="center right")
    return _save(fig, out / "admissibility.png")


def passive_state(out: Path, data: dict[str, Any]) -> Path:
    """The silo's active and passive Rankine states (paper Fig. activepassive, §III.B;
    theory §18.4): their major-stress chains and slip lines, the SFR drift of each, and
    the SFR flow on each in a 20 x 12 d silo with a 4 d orifice."""
    from .domain import silo_domain
    from .fields import drift

    plt = _plt()
    fig, axs = plt.subplots(2, 2, figsize=(9.0, 6.6))
    phi, s, w, h = 30.0, 0.5, 20.0, 12.0
    eps = math.radians(45.0 - phi / 2)
    for col, (name, psi0, k) in enumerate((("active", math.pi / 2, 1 + s), ("passive", 0.0, 1 - s))):
        ax = axs[0, col]
        for c in np.arange(-30.0, 31.0, 2.0):  # the two slip-line families: straight lines at psi +/- eps
            for a, style in ((psi0 + eps, "-"), (psi0 - eps, "--")):
                t = np.array([-40.0, 40.0])
                ax.plot(c + t * math.cos(a), h / 2 + t * math.sin(a), style, color="0.7", lw=0.6)
        for c in np.arange(-9.0, 10.0, 1.5):  # major-stress chains
            if psi0:
                ax.plot([c, c], [0, h], color="k", lw=1.2)
            else:
                ax.plot([-w / 2, w / 2], [c + h / 2, c + h / 2], color="k", lw=1.2)
        dom = silo_domain(w, h, 4.0, 0.25)
        y = np.meshgrid(dom.x, dom.y)[1]
        p = (h - y) / k
        psi = np.full_like(p, psi0)
        dx, dy, _ = drift(p, psi, phi, dom.cell)
        ax.annotate("", xy=(0, h / 2 + 3 * float(dy[0, 0])), xytext=(0, h / 2),
                    arrowprops=dict(arrowstyle="-|>", color="C3", lw=2))
        ax.set_xlim(-w / 2, w / 2)
        ax.set_ylim(0, h)
        ax.set_aspect("equal")
        ax.set_title(f"{name} state: major stress chains (black), slip lines (grey)\n"
                     f"psi = {math.degrees(psi0):.0f}°, spot drift ({float(dx[0, 0]) + 0.0:+.0f}, {float(dy[0, 0]) + 0.0:+.0f}) (red)",
                     fontsize=8)
        f = dom.flow((p, psi), phi=phi, spot_size=3.0)
        speed = np.hypot(f.u[0], f.u[1])
        j = int(8.0 / dom.cell)
        ratio = float(f.u[1][j, 0] / f.u[1][j, dom.nx // 2])
        data[f"rankine_{name}_wall_centre_ratio_8d"] = round(ratio, 6)
        ax = axs[1, col]
        im = ax.imshow(speed, origin="lower", extent=(-w / 2, w / 2, 0, h), vmin=0, vmax=0.8, cmap="viridis")
        ax.set_aspect("equal")
        ax.set_title(f"SFR, {name} state (L_s = 3 d)\nwall / centre speed at 8 d: {ratio:.3f}", fontsize=8)
        ax.set_xlabel("x (d)")
    fig.colorbar(im, ax=axs[1, 1], shrink=0.8, label="speed / mean exit speed")
    for ax in axs[:, 0]:
        ax.set_ylabel("y (d)")
    return _save(fig, out / "passive_state.png")


def composite(out: Path, data: dict[str, Any]) -> Path:
    plt = _plt()
    fig, axs = plt.subplots(1, 2, figsize=(8.4, 3.5))
    c = Couette(r_w=40.0, spot_size=3.0)
    cc = c.composite(0.1, beta=1.0)
    ax = axs[0]
    ax.plot(cc.s, cc.u_sfr, "--", color="0.5", label="SFR (normalised)")
    ax.plot(cc.s, cc.u_bag, ":", color="k", label="Bagnold part, beta = 1")
    ax.plot(cc.s, cc.u, "-", color="k", label=f"composite, alpha = {cc.alpha:.2f}")
    ax.axvspan(0, cc.excess.width, color="0.9", label=f"excess > 0: {cc.excess.width:.2f} d")
    ax.set_xlim(0, 8)
    ax.set_xlabel("r - r_w (d)")
    ax.set_ylabel("u / u(wall)")
    ax.set_title("Couette r_w = 40 d, Delta tau = tau_w/10", fontsize=9)
    ax.legend(fontsize=7)
    pd = PlateDrag(q0=10.0, spot_size=5.0)
    ph = math.radians(pd.phi)
    tau0 = pd.q0 * math.sin(ph) * math.cos(ph)  # plate shear stress (f_g d)
    pc = pd.composite(0.1 * tau0, beta=0.5)
    ax = axs[1]
    ax.plot(pc.u_sfr, pc.s, "--", color="0.5", label="SFR (normalised)")
    ax.plot(pc.u_bag, pc.s, ":", color="k", label="Bagnold part, beta = 0.5")
    ax.plot(pc.u, pc.s, "-", color="k", label=f"composite, alpha = {pc.alpha:.2f}")
    ax.axhspan(0, pc.excess.width, color="0.9", label=f"excess > 0: {pc.excess.width:.2f} d")
    ax.set_ylim(10, 0)
    ax.set_xlim(0, 1.02)
    ax.set_xlabel("u / u(plate)")
    ax.set_ylabel("depth (d)")
    ax.set_title("Plate q0 = 10 d, L_s = 5 d, Delta tau = tau_0/10", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    data["couette_excess_width_rw40"] = {
        "torque_(r_w/r)^2": round(c.excess(0.1, "torque").width, 4),
        "linear_r_w/r": round(c.excess(0.1, "linear").width, 4),
        "paper": 1.4,
    }
    return _save(fig, out / "composite.png")


def silo_kinematic(out: Path, data: dict[str, Any], heights: Sequence[float] = (5.0, 10.0, 20.0, 40.0)) -> Path:
    plt = _plt()
    fig, axs = plt.subplots(1, 2, figsize=(8.4, 3.5))
    bs = {}
    for ax, ls in zip(axs, (3.0, 5.0)):
        res = Silo(phi=30.0, spot_size=ls, width=80.0, height=60.0, orifice=max(4.0, ls), cell=0.5).solve()
        b = 0.5 * ls
        for z in heights:
            v = res.profile(z, "u")
            flux = float(v.sum() * res.cell)
            (line,) = ax.plot(res.x, v / flux, label=f"z = {z:g} d")
            ax.plot(res.x, kinematic_velocity(res.x, z, b), ":", color=line.get_color())
        bs[f"L_s={ls:g}"] = [round(float(x), 3) for x in res.kinematic_b(list(heights))["slope"]]
        ax.set_xlim(-20, 20)
        ax.set_xlabel("x (d)")
        ax.set_ylabel("v / flux (1/d)")
        ax.set_title(f"silo, L_s = {ls:g} d: SFR (solid), KM b = {b:g} d (dotted)", fontsize=9)
        ax.legend(fontsize=7)
    data["silo_kinematic_b_slope"] = {"heights": list(heights), **bs}
    return _save(fig, out / "silo_kinematic.png")


def slip_lines(out: Path, phi: float = 30.0) -> Path:
    """The paper's slip-line figures (silodrift, heapdrift, drag, couette): both
    slip-line families of the exact stress state with the spot drift on top, for the
    wide silo (active state, drift straight up), the heap layer (heap frame, x
    downhill: one family parallel to the surface), plate dragging (q0 = 1, plate at
    y = 0) and the annular Couette cell (r_w = 15 d, no gravity: inward drift)."""
    import math

    from . import _core
    from .fields import drift as drift_field
    from .plot import slip_line_figure

    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10, 8.6))
    s, c = math.sin(math.radians(phi)), math.cos(math.radians(phi))
    x = np.linspace(-15, 15, 61)
    y = np.linspace(0.25, 20, 40)
    X, Y = np.meshgrid(x, y)
    p = (40 - Y) / (1 + s)
    psi = np.full_like(p, math.pi / 2)
    dx, dy, _ = drift_field(p, psi, phi, float(x[1] - x[0]))
    slip_line_figure(x, y, psi, phi, drift=(dx, dy), ax=axes[0, 0], title="wide silo (active state)", density=0.7)
    x = np.linspace(-10, 10, 81)
    y = np.linspace(-10, -0.1, 41)
    X, Y = np.meshgrid(x, y)
    P, PS = (a.reshape(X.shape) for a in _core.exact_heap(phi, X.ravel(), Y.ravel(), frame="heap"))
    dx, dy, _ = drift_field(P, PS, phi, float(x[1] - x[0]), body=(s, -c))
    slip_line_figure(x, y, PS, phi, drift=(dx, dy), ax=axes[0, 1], title="heap layer (heap frame, x downhill)", density=0.7)
    x = np.linspace(0, 20, 81)
    y = np.linspace(-15, -0.1, 60)
    X, Y = np.meshgrid(x, y)
    P, PS = (a.reshape(X.shape) for a in _core.exact_plate_drag(phi, 1.0, X.ravel(), Y.ravel()))
    dx, dy, _ = drift_field(P, PS, phi, float(x[1] - x[0]))
    slip_line_figure(x, y, PS, phi, drift=(dx, dy), ax=axes[1, 0], title="plate dragging (q0 = 1, plate at y = 0)",
                     density=0.7)
    rw = 15.0
    x = np.linspace(-30, 30, 121)
    X, Y = np.meshgrid(x, x)
    R = np.hypot(X, Y)
    mask = (R > rw + 0.3) & (R < 29.5)
    Xs, Ys = np.where(mask, X, 1.5 * rw), np.where(mask, Y, 0.0)
    P, PS = (a.reshape(X.shape) for a in _core.exact_couette(phi, rw, Xs.ravel(), Ys.ravel()))
    dx, dy, _ = drift_field(P, PS, phi, float(x[1] - x[0]), body=(0.0, 0.0))
    dx, dy = np.where(mask, dx, np.nan), np.where(mask, dy, np.nan)
    slip_line_figure(x, x, PS, phi, drift=(dx, dy), mask=mask, ax=axes[1, 1],
                     title="annular Couette (r_w = 15 d, no gravity)", density=0.7)
    return _save(fig, out / "slip_lines.png")


def rough_silo_shocks(out: Path) -> Path:
    from .geometries import RoughSilo
    from .plot import shock_flow_figure

    r = RoughSilo(phi=30, phi_w=30, width=20, height=40, orifice=6, cell=0.25, stress="march")
    dom = r.domain()
    st = r.stress_field(dom)
    fig = shock_flow_figure(dom.flow(st, phi=30, spot_size=3), st,
                            title="silo with fully rough walls ($\\phi_w=\\phi=30°$, $L_s$ = 3 d): marched stress, drift, SFR velocity")
    return _save(fig, out / "rough_silo_shocks.png")


def shock_strip(out: Path) -> Path:
    from .domain import silo_domain
    from .marching import march_strip, shock_states
    from .plot import shock_flow_figure

    phi = 30.0
    (pl, ql), (pr, qr) = shock_states(phi, 20.0, math.pi / 2, 0.3)
    d = silo_domain(40, 30, 8, 0.25)
    left = d.x < -8
    m = march_strip(phi, 40, 30, np.where(left, pl, pr), np.where(left, ql, qr), gravity=1.0, grid=d)
    fig = shock_flow_figure(d.flow(m, phi=phi, spot_size=3), m,
                            title="heavy strip with a stress shock (traction continuous), SFR drainage through it")
    return _save(fig, out / "shock_strip.png")


def hopper(out: Path) -> Path:
    from .geometries import Hopper
    from .plot import shock_flow_figure

    hp = Hopper(phi=30, phi_w=20, theta_w=20, orifice=6, height=30, cell=0.25, stress="march")
    dom = hp.domain()
    st = hp.stress_field(dom)
    fig = shock_flow_figure(dom.flow(st, phi=30, spot_size=3), st,
                            title="wedge hopper ($\\theta_w$ = 20°, $\\phi_w$ = 20°, staircase walls) on the marched "
                                  "stress: the level top's corner discontinuities")
    return _save(fig, out / "hopper.png")


def derived_fields(out: Path) -> Path:
    """Shear rate and the zones of negative plastic power (P = -S:D < 0, hatched) of the
    rough silo and the wedge hopper on the marched stress (theory §11)."""
    plt = _plt()
    from .geometries import Hopper, RoughSilo
    from .plot import derived_axes

    cases = ((RoughSilo(phi=30, phi_w=20, width=20, height=40, orifice=6, cell=0.25, stress="march"),
              "rough silo ($\\phi_w$ = 20°)"),
             (Hopper(phi=30, phi_w=20, theta_w=15, orifice=6, height=30, cell=0.25, stress="march"),
              "wedge hopper ($\\theta_w$ = 15°, $\\phi_w$ = 20°)"))
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 6.2))
    for ax, (preset, name) in zip(axes, cases):
        d = preset.solve().derived()
        m = derived_axes(d, ax, title=f"{name}\nshear rate; hatched: P < 0 ({100 * d.negative_fraction():.0f} % of the area)")
        fig.colorbar(m, ax=ax, shrink=0.8).set_label("shear rate (mean exit speed / d)")
    return _save(fig, out / "derived_fields.png")


def vessels_3d(out: Path) -> Path:
    import matplotlib.pyplot as plt

    from .axisymmetric import ConicalHopper, CylindricalSilo
    from .marching import janssen_saturation

    cyl = CylindricalSilo(phi=30, phi_w=20, diameter=20, height=40, orifice=6, cell=0.25)
    cone = ConicalHopper(phi=30, phi_w=20, theta_w=15, orifice=6, height=30, cell=0.25)
    fc, fh = cyl.solve(), cone.solve()
    fig, axes = plt.subplots(2, 2, figsize=(9.5, 8.5))
    for ax, f, name in ((axes[0, 0], fc, "cylindrical silo ($\\phi_w$ = 20°)"),
                        (axes[0, 1], fh, "conical hopper ($\\theta_w$ = 15°, $\\phi_w$ = 20°, filling state)")):
        d = f.domain
        speed = np.where(d.material, np.hypot(f.u_x, f.u_y), np.nan)
        full = np.concatenate([speed[:, ::-1], speed], axis=1)
        r = np.concatenate([-d.x[::-1], d.x])
        im = ax.pcolormesh(r, d.y, full, shading="nearest", cmap="viridis", vmax=np.nanpercentile(full, 99))
        ax.set_aspect("equal")
        ax.set(xlabel="r (d)", ylabel="z (d)", title=name)
        fig.colorbar(im, ax=ax, label="speed / mean exit speed", shrink=0.8)
    ax = axes[1, 0]
    for vessel, f, label in ((cyl, fc, "cylinder"), (cone, fh, "cone")):
        z, v = vessel.centreline(f)
        ax.semilogy(z, v, label=label)
    ax.set(xlabel="z (d)", ylabel="centreline downward speed", title="centreline (column next to the axis)")
    ax.legend()
    ax = axes[1, 1]
    tall = CylindricalSilo(phi=30, phi_w=20, diameter=20, height=300, orifice=6, cell=0.25)
    depth, sn, _ = tall.wall_stresses()
    ax.plot(depth, sn, label="marched wall normal stress")
    ax.axhline(janssen_saturation(20, 10), ls="--", color="k", label="Janssen $f_g R/(2\\tan\\phi_w)$")
    ax.set(xlabel="depth (d)", ylabel="$\\sigma_n$ ($f_g d$)", title="rough cylinder, R = 10 d: wall load")
    ax.legend()
    return _save(fig, out / "vessels_3d.png")


def wall_loads(out: Path) -> Path:
    """Wall loads (theory §12): the rough silo's and the rough cylinder's wall normal
    stress against depth with Janssen's curve (K of the marched state) and its
    saturation, and a wedge hopper's sigma_n and tau on both walls."""
    plt = _plt()
    from .axisymmetric import CylindricalSilo
    from .geometries import Hopper, RoughSilo

    cases = ((RoughSilo(phi=30, phi_w=20, width=20, height=400, stress="march"), "rough silo, W = 20 d"),
             (CylindricalSilo(phi=30, phi_w=20, diameter=20, height=200), "rough cylinder, R = 10 d"),
             (Hopper(phi=30, phi_w=20, theta_w=15, orifice=6, height=30, stress="march"),
              "wedge hopper, $\\theta_w$ = 15°"))
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.6))
    for ax, (preset, name) in zip(axes, cases):
        w = preset.wall_loads()
        w.plot(ax=ax)
        ax.set_title(f"{name}, $\\phi_w$ = 20° ({w.source})\nfloor + walls - weight: {w.balance():.1e} of the weight",
                     fontsize=9)
    return _save(fig, out / "wall_loads.png")


def switch(out: Path) -> Path:
    """The switch (theory §17): the wall normal stress of a bin on a wedge hopper against
    depth in filling and in discharge (marched), the slice method (Janssen in the bin, the
    hopper slice with EN 1991-4's F_f / F_e below), and the bin's own Janssen curve carried
    on past the transition."""
    plt = _plt()
    from .binhopper import BinHopper
    from .walls import janssen

    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    for w, colour in ((BinHopper(state="filling").wall_loads(), "tab:blue"),
                      (BinHopper(state="discharge").wall_loads(), "tab:red")):
        state = w.params.state
        sw = w.switch
        assert sw is not None
        ax.plot(w.sigma_n.mean(axis=0), w.depth, color=colour, label=f"{state}, marched (switch ratio {sw['ratio']:.2f})")
        ax.plot(w.janssen, w.depth, "--", color=colour, lw=1,
                label=f"{state}, slice method (F = {sw['slice_factor']:.3f}, ratio {sw['slice_ratio']:.2f})")
    ax.plot(janssen(w.depth, w.half_width, w.phi_w, w.k), w.depth, "k:", lw=1, label=f"Janssen of the bin (K = {w.k:.3f})")
    ax.axhline(sw["depth"], color="0.6", lw=0.8)
    ax.invert_yaxis()
    ax.set_xlabel("wall normal stress $\\sigma_n$ ($f_g d$)")
    ax.set_ylabel("depth below the free surface (d)")
    ax.set_title(f"bin (W = 16 d) on a wedge hopper, $\\phi$ = 40°, $\\phi_w$ = 10°, $\\theta_w$ = 10°\n"
                 f"discharge: marched switch {sw['difference'] * 100:+.1f} % of the slice estimate", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, out / "switch.png")


def mass_flow_chart(out: Path) -> Path:
    """The mass-flow limit (theory §15): the smallest wall-cell speed ratio ``|u| / v_mean``
    below the top ``L_s`` against the wedge angle (the stagnation threshold 0.05 marks the
    plane limit), the plane chart from the stagnation criterion at cells 1 and 0.5 d
    (lower bounds where the walls never stagnate), and the cone's chart (the flow-run
    limit, the conical radial-field limit and Jenike's closed form). Coarse grids to stay
    fast; theory §15.3 has the convergence to 0.125 d."""
    from .massflow import _check, _evaluate
    from .massflow import mass_flow_chart as chart

    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.6))
    ax = axes[0]
    angles = np.array([5.0, 15.0, 25.0, 35.0, 50.0, 65.0, 79.0])
    for i, (phi, phi_w) in enumerate(((30, 10), (30, 20), (40, 10), (40, 20), (40, 30))):
        run = _check(phi, phi_w, "planar", 1.0, 6.0, 40.0, 3.0, "stagnant", 0.05)
        r = [_evaluate(run, float(t)) for t in angles]
        ax.plot(angles, r, "o-", ms=3, color=f"C{i}", label=rf"$\phi = {phi}°$, $\phi_w = {phi_w}°$")
    ax.axhline(0.05, color="k", ls=":", lw=0.8, label="stagnant (0.05 of the mean)")
    ax.set_yscale("log")
    ax.set_xlabel(r"wedge half-angle $\theta_w$ (°)")
    ax.set_ylabel(r"smallest wall-cell $|u|/\bar v$ below the top $L_s$")
    ax.set_title("wedge on the radial field (cell 1 d): smooth walls stagnate", fontsize=9)
    ax.legend(fontsize=7)
    plane = chart(phi=(30.0, 40.0), phi_w=(10.0, 15.0, 20.0, 25.0, 30.0), frame="planar", cells=(1.0, 0.5), step=10.0,
                  tol=0.5)
    plane.plot(ax=axes[1], title="wedge: no stagnant wall cell below the top $L_s$ (rougher walls: wider)")
    cone = chart(phi=(30.0, 40.0), phi_w=(20.0, 25.0, 30.0), frame="axisymmetric", cells=(1.0,), step=15.0, tol=1.0,
                 theta_range=(2.0, 47.0), height=30.0)
    cone.plot(ax=axes[2], title="cone: flow-run limit = radial-field limit")
    return _save(fig, out / "mass_flow_chart.png")


def paper_numbers() -> dict[str, Any]:
    """The measured values of theory §8 (default normalisation)."""
    hw = {p: Couette(phi=p, r_w=80.0).solve().half_width for p in (20.0, 25.0, 30.0, 50.0)}
    r15 = Couette(r_w=15.0).solve()
    r100 = Couette(r_w=100.0).solve()
    band = float(np.max(np.abs(r15.u_norm - np.interp(r15.s, r100.s, r100.u_norm))))
    c80 = Couette(r_w=80.0).solve()
    return {
        "heap_decay_length_Ls3_phi30": round(Heap().solve().decay_length_fit, 5),
        "heap_decay_length_formula": round(heap_decay_length(30.0, 3.0), 5),
        "couette_half_width_spread_20_30": round(max(hw[20.0], hw[25.0], hw[30.0]) - min(hw[20.0], hw[25.0], hw[30.0]), 5),
        "couette_half_width_spread_20_50": round(hw[50.0] - hw[20.0], 5),
        "couette_rw80_Ls3": {"half_width": round(c80.half_width, 5), "slip_ratio": round(c80.slip_ratio, 5),
                             "u_star_decay_length": round(c80.decay_length(), 4),
                             "rigid_rotation": c80.rigid_rotation},
        "couette_profile_band_rw15_vs_rw100": round(band, 4),
        "normalisation": "amplitude and rigid motion on u*, disk kernel, divided by convolved wall value",
    }


def mc_arrival_comparison(runs: int = 16, spot_volume: float = 0.0125, substeps: int = 32, seed: int = 0,
                          release: int = 12, field: str = "u", steps: int = 100, tracers: int = 256,
                          depth: float = 0.5, bins: int = 4) -> Any:
    """The Monte Carlo drain's tracers against the continuum RTD (theory §13.4) on a
    16 x 16 d silo (orifice 4 d, L_s = 3 d), by :func:`sfr.residence.monte_carlo_rtd`
    (which documents the parameters). Returns its :class:`sfr.residence.DrainComparison`."""
    from .residence import monte_carlo_rtd

    return monte_carlo_rtd(Silo(width=16, height=16, orifice=4, spot_size=3, cell=0.5), runs=runs, tracers=tracers,
                           depth=depth, spot_volume=spot_volume, substeps=substeps, steps=steps, release=release,
                           bins=bins, field=field, seed=seed)


def residence(out: Path) -> Path:
    """Streamlines coloured by travel time and the RTDs of a silo and a wedge hopper,
    and the Monte Carlo tracers' arrival times against the continuum (theory §13)."""
    from .geometries import Hopper
    from .silo import Silo

    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10.5, 8.6))
    silo = Silo(width=40, height=40, orifice=4, cell=0.5).solve().residence_times(120)
    hop = Hopper(theta_w=20, orifice=6, height=30, cell=0.5, stress="march").solve().residence_times(120)
    silo.plot(axes[0, 0])
    hop.plot(axes[0, 1])
    axes[0, 0].set_title(f"silo 40 x 40 d, orifice 4 d: {silo.ordering()}, mean T / (V/Q) = "
                         f"{silo.mean_time / silo.volume_over_discharge:.3f}", fontsize=8)
    axes[0, 1].set_title(f"hopper 20°: {hop.ordering()}, mean T / (V/Q) = "
                         f"{hop.mean_time / hop.volume_over_discharge:.3f}", fontsize=8)
    ax = axes[1, 0]
    for rt, name, colour in ((silo, "silo", "C0"), (hop, "hopper", "C1")):
        tq = rt.time[~rt.stalled] / rt.volume_over_discharge
        ts = np.sort(tq)
        ax.step(ts, np.arange(1, len(ts) + 1) / len(rt.time), where="post", color=colour, label=f"{name}: F(t)")
    ax.set_xscale("log")
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("residence time / (V/Q)")
    ax.set_ylabel("F: share of the discharge out")
    ax.axvline(1.0, color="k", ls=":", lw=0.8)
    ax.legend(fontsize=8)
    ax.set_title("cumulative RTD (equal-flux streamlines through u*)", fontsize=8)
    mc = mc_arrival_comparison()
    ax = axes[1, 1]
    mc.plot(ax=ax)
    ax.set_xlabel("arrival at the orifice after release 0.5 d below the surface (dt)")
    ax.set_title(f"16 x 16 d silo: {mc.runs} drains, V_s = 0.0125 d², 32 substeps, 12 dt warm-up\n"
                 f"quartiles (dotted): Hotelling p = {mc.p_value:.2f}; MC - continuum = "
                 f"{mc.mean_difference:.2f} ± {mc.stderr:.2f} dt", fontsize=8)
    fig.suptitle("Residence times: streamlines from the free surface, RTD, and the Spot Model's tracers", fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "residence.png")


def flow_pattern(out: Path) -> Path:
    """Stagnant zones (grey, hatched) and the flowing zone's edges (red) on the speed
    ratio ``|u| / v_mean`` of a wide low silo (funnel flow), a taller one (expanded), a
    steep hopper (mass flow) and a flat-bottomed cylinder (axisymmetric; theory §14)."""
    from .axisymmetric import CylindricalSilo
    from .geometries import Hopper
    from .silo import Silo

    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10.5, 7.6))
    cases = [(Silo(width=40, height=12, orifice=4, cell=0.5), "silo W 40 d, H 12 d, orifice 4 d"),
             (Silo(width=40, height=30, orifice=4, cell=0.5), "silo W 40 d, H 30 d, orifice 4 d"),
             (Hopper(theta_w=10, phi_w=20, orifice=6, height=30, cell=0.5), "hopper theta_w 10°, phi_w 20°, orifice 6 d"),
             (CylindricalSilo(diameter=40, height=20, orifice=4, phi_w=20, cell=0.5),
              "cylinder D 40 d, H 20 d, orifice 4 d, phi_w 20° (r, z)")]
    for ax, (preset, label) in zip(axes.ravel(), cases):
        fp = preset.solve().flow_pattern()
        fp.plot(ax, title=f"{label}:\n{fp.regime.value.upper()} flow, stagnant {100 * fp.stagnant_fraction:.1f} % "
                          f"of the volume, transition {fp.transition_height:g} d")
    fig.suptitle("Flow pattern: stagnant where |u| < 0.05 x the section's mean downward speed (phi 30°, L_s 3 d)",
                 fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "flow_pattern.png")


def velocity_correlation(out: Path) -> Path:
    """The paper's Fig. corr from the discrete Spot Model: the correlation of the
    instantaneous displacements of tracer pairs against their separation, horizontal and
    vertical, at L_s = 3 and 5 d, with the disk overlap predicted for the input L_s
    (theory §5.6; ``SpotDrain.velocity_correlation``)."""
    from .montecarlo import SpotSimulation
    from .silo import Silo

    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.2))
    rng = np.random.default_rng(0)
    tracers = np.column_stack([rng.uniform(-8, 8, 800), rng.uniform(12, 38, 800)])
    for ax, ls in zip(axes, (3.0, 5.0)):
        sim = SpotSimulation(Silo(width=24, height=40, orifice=6, spot_size=ls, cell=0.5), substeps=1)
        corr = sim.drain(130, tracers, spot_volume=0.25, seed=1).velocity_correlation()
        corr.plot(ax)
        ax.set_title(f"$L_s$ = {ls:g} d, $V_s$ = 0.25 d$^2$, 24 x 40 d silo, {corr.frames} frames: "
                     f"fitted {corr.length[0]:.2f} / {corr.length[1]:.2f} d", fontsize=8)
    fig.suptitle("Spot Model: correlation of instantaneous tracer displacements (one spot substep per frame)",
                 fontsize=10)
    return _save(fig, out / "velocity_correlation.png")


FORMATS = ("png", "pdf", "svg")


def write_figures(outdir: str | Path, formats: Sequence[str] = ("png",)) -> dict[str, Path]:
    """Writes every figure and ``paper_numbers.json`` into ``outdir``: PNG at 300 dpi,
    and each figure also as every other format in ``formats`` (``"pdf"``, ``"svg"``:
    vectors), all in one style (:data:`sfr.plot.STYLE`, symbols in mathtext). Returns
    the PNG paths by figure name.

    Examples
    --------
    >>> import tempfile, sfr.paper
    >>> sfr.paper.write_figures(tempfile.mkdtemp(), formats=("png", "tiff"))
    Traceback (most recent call last):
    ...
    ValueError: invalid formats = ('png', 'tiff'): allowed some of png, pdf, svg
    """
    from .plot import style

    fmts = tuple(str(f).lower().lstrip(".") for f in ([formats] if isinstance(formats, str) else formats))
    if not set(fmts) <= set(FORMATS):
        raise ValueError(f"invalid formats = {tuple(formats)!r}: allowed some of {', '.join(FORMATS)}")
    token = _FORMATS.set(("png",) + tuple(f for f in dict.fromkeys(fmts) if f != "png"))
    try:
        with style():
            return _write_figures(Path(outdir))
    finally:
        _FORMATS.reset(token)


def _write_figures(out: Path) -> dict[str, Path]:
    out.mkdir(parents=True, exist_ok=True)
    data: dict[str, Any] = paper_numbers()
    files = {
        "couette_radii": couette_radii(out),
        "couette_annular": couette_annular(out),
        "frictionband": frictionband(out, data),
        "widthdrag": widthdrag(out, data),
        "plate_drag": plate_drag(out),
        "sfrbag": sfrbag(out, data),
        "composite": composite(out, data),
        "rapid_heap": rapid_heap(out, data),
        "flow_rules": flow_rules(out, data),
        "passive_state": passive_state(out, data),
        "admissibility": admissibility(out, data),
        "silo_kinematic": silo_kinematic(out, data),
        "slip_lines": slip_lines(out),
        "rough_silo_shocks": rough_silo_shocks(out),
        "shock_strip": shock_strip(out),
        "hopper": hopper(out),
        "vessels_3d": vessels_3d(out),
        "derived_fields": derived_fields(out),
        "wall_loads": wall_loads(out),
        "residence": residence(out),
        "flow_pattern": flow_pattern(out),
        "velocity_correlation": velocity_correlation(out),
        "switch": switch(out),
        "mass_flow_chart": mass_flow_chart(out),
    }
    (out / "paper_numbers.json").write_text(json.dumps(data, indent=1, default=float))
    files["numbers"] = out / "paper_numbers.json"
    return files


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1 or args[0] in ("-h", "--help"):
        print("usage: python -m sfr.paper OUTDIR   (writes the paper's figures as PNG)")
        return 0 if args and args[0] in ("-h", "--help") else 2
    for name, path in write_figures(args[0]).items():
        print(f"{name}: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
