"""PNG plots of closed-loop runs (matplotlib, Agg backend, no screen needed).

Titles and labels name the theorem whose bound applies (Theorem 2 [9], 3 [38] or
4 [56], :func:`~dcarc_gen.verify.metrics.theorem_of`) and the signals by their
names in the spec (the controller's output is the plant input, or the input v of
the input dynamics).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dcarc_gen.verify.metrics import V_TOLERANCE, Theorem, command_name, theorem_of


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _log_axes(ax, title: str, ylabel: str | None = None) -> None:
    """Log-scale y, time on x, a legend and a grid (the error and V plots)."""
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)


def run_plots(design, rs, log, result, out_dir: Path, stem: str) -> list[Path]:
    """Tracking error with its bound, the controller output, θ̂ against truth, V against
    the theorem's bound.

    Parameters
    ----------
    design : Design
    rs : ResolvedScenario
    log : RunLog
    result : RunResult
        Its ``signals`` (from :func:`~dcarc_gen.verify.metrics.lyapunov_signals`).
    out_dir : Path
    stem : str
        Prefix of the file names.

    Returns
    -------
    list of Path
        ``<stem>_error.png``, ``<stem>_u.png``, ``<stem>_theta.png``, ``<stem>_V.png``.
    """
    plt = _plt()
    out_dir.mkdir(parents=True, exist_ok=True)
    thm = theorem_of(design)
    sig = result.signals
    t = log.t
    files = []

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, np.abs(sig["e"][:, 0]), label="|e₁| (true state)")
    ax.plot(t, sig["e1_bound"], "--", label=f"bound from {thm.V} ≤ {thm.label}")
    ax.axhline(design.e1_final_bound, color="gray", lw=0.8, ls=":",
               label=f"guaranteed final |e₁| ({thm.name})")
    _log_axes(ax, f"{design.name} / {rs.name}: tracking error", "|e₁|")
    files.append(_save(fig, out_dir / f"{stem}_error.png", plt))

    cmd = command_name(design)
    if design.backstepping is not None:  # the command v, and the plant input u it drives
        fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
        ax2.plot(t, log.x[:, design.n], lw=0.8)
        ax2.set_xlabel("t [s]")
        ax2.set_ylabel(design.spec.plant.input)
        ax2.set_title(f"plant input {design.spec.plant.input} (a state of the input "
                      "dynamics)")
        ax2.grid(True, alpha=0.3)
        title = f"control command {cmd} (input of the input dynamics, {thm.name})"
    else:
        fig, ax = plt.subplots(figsize=(8, 3.5))
        ax.set_xlabel("t [s]")
        title = f"control input {cmd}"
    ax.plot(t[:-1], log.u, lw=0.8)
    ax.set_ylabel(cmd)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    files.append(_save(fig, out_dir / f"{stem}_u.png", plt))

    p = design.n_p
    fig, axes = plt.subplots(p, 1, figsize=(8, 2.0 * p + 0.5), sharex=True, squeeze=False)
    for i, name in enumerate(design.param_names):
        ax = axes[i, 0]
        ax.plot(t, log.theta_hat[:, i], label=f"θ̂_{name}")
        ax.axhline(rs.theta[i], color="k", ls="--", lw=1, label="true")
        ax.axhline(design.theta_min[i], color="r", lw=0.6)
        ax.axhline(design.theta_max[i], color="r", lw=0.6, label="Ω_θ")
        ax.legend(loc="right", fontsize=7)
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("t [s]")
    axes[0, 0].set_title("parameter estimates")
    files.append(_save(fig, out_dir / f"{stem}_theta.png", plt))

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, np.maximum(sig["V"], 1e-300), label=thm.V)
    ax.plot(t, np.maximum(sig["bound"], 1e-300), "--", label=f"{thm.label} bound")
    _log_axes(ax, f"{thm.V} against the {thm.label} bound (max ratio over t > 0: "
              f"{result.metrics['V_over_bound_max']:.3g}; {thm.V}(0) = "
              f"{result.metrics['V_0']:.3g})")
    files.append(_save(fig, out_dir / f"{stem}_V.png", plt))
    return files


def comparison_plot(rows: list, out: Path) -> Path:
    """The comparison's means against the Γ scale (DRC, Γ = 0, as horizontal lines).

    Parameters
    ----------
    rows : list of dict
        :func:`~dcarc_gen.verify.harness.summary_rows` (one per law, Γ, noise).
    out : Path

    Returns
    -------
    Path
    """
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    keys = [("rms_e1_after_transient", "RMS e₁ after transient"), ("rms_du", "RMS Δu"),
            ("theta_error_rms", "RMS θ̂ error / box width")]
    groups = sorted({(r["law"], r["noise"]) for r in rows})
    for ax, (key, title) in zip(axes, keys):
        for law, noise in groups:
            sel = sorted((r for r in rows if r["law"] == law and r["noise"] == noise),
                         key=lambda r: r["gamma_scale"])
            label = f"{law}{' + noise' if noise else ''}"
            if law == "drc":
                ax.axhline(sel[0][key], ls="--" if noise else ":", color="gray", lw=1,
                           label=f"{label} (Γ = 0)")
                continue
            ax.plot([r["gamma_scale"] for r in sel], [r[key] for r in sel], "o-", label=label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("Γ scale")
        ax.set_title(f"{title} (mean over runs)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    return _save(fig, out, plt)


def monte_carlo_plot(results: list, out: Path, thm: Theorem | None = None) -> Path:
    """Histograms of max |e₁| after the transient and of max V/bound over t > 0."""
    plt = _plt()
    label = f"{thm.V}/bound {thm.tag}" if thm is not None else "V/bound"
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    axes[0].hist([r.metrics["max_abs_e1_after_transient"] for r in results], bins=20)
    axes[0].set_title("max |e₁| after the transient")
    axes[1].hist([r.metrics["V_over_bound_max"] for r in results], bins=20)
    axes[1].axvline(V_TOLERANCE, color="r", ls="--", label="tolerance")
    axes[1].set_title(f"max {label} over t > 0, per run")
    axes[1].legend()
    return _save(fig, out, plt)


def sliding_response(design, w: np.ndarray) -> np.ndarray:
    """G_ξ(jω) [26] at the frequencies ``w`` [rad/s] (complex)."""
    from dcarc_gen.design.linear import sliding_polynomials

    num, den = sliding_polynomials(design.lin)
    s = 1j * np.asarray(w, dtype=float)
    return np.polyval(num, s) / np.polyval(den, s)


def sliding_bode(design, out: Path) -> Path:
    """Bode plot of G_ξ(s) [26] (e_1 = G_ξ ξ, the sliding dynamics the poles place), from
    a decade below its slowest pole to a decade above its fastest, with the Nyquist
    frequency π/T of the sampled loop marked."""
    plt = _plt()
    poles = np.abs(np.asarray(design.lin.poles))
    lo, hi = (float(poles.min()), float(poles.max())) if poles.size else (1.0, 1.0)
    w = np.logspace(np.log10(lo) - 2, np.log10(hi) + 2, 400)
    g = sliding_response(design, w)
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    axes[0].semilogx(w, 20 * np.log10(np.abs(g)), label="|G_ξ(jω)|")
    axes[0].set_ylabel("magnitude [dB]")
    axes[0].set_title(f"G_ξ(s) [26] of {design.name}: e₁ = G_ξ ξ")
    axes[1].semilogx(w, np.degrees(np.unwrap(np.angle(g))), label="arg G_ξ(jω)")
    axes[1].set_ylabel("phase [deg]")
    axes[1].set_xlabel("ω [rad/s]")
    nyquist = np.pi / design.sample_time
    for ax in axes:
        if nyquist <= w[-1]:
            ax.axvline(nyquist, color="r", ls="--", label="π/T (Nyquist)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    return _save(fig, out, plt)


def figure_texts(fig) -> list[str]:
    """Every title, axis label and legend entry of a figure, in axes order."""
    out: list[str] = []
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        legend = ax.get_legend()
        if legend is not None:
            out += [t.get_text() for t in legend.get_texts()]
    return [t for t in out if t]


def _save(fig, path: Path, plt) -> Path:
    """Write a PNG whose metadata repeat its texts (``Title``: the first title,
    ``Description``: :func:`figure_texts`, one a line), so they can be read back."""
    fig.tight_layout()
    texts = figure_texts(fig)
    fig.savefig(path, dpi=110, metadata={"Title": texts[0] if texts else path.stem,
                                         "Description": "\n".join(texts)})
    plt.close(fig)
    return path
