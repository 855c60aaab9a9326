"""PNG plots of closed-loop runs (matplotlib, Agg backend, no screen needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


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
    """Tracking error with its bound, control input, θ̂ against truth, V against [38]."""
    plt = _plt()
    out_dir.mkdir(parents=True, exist_ok=True)
    sig = result.signals
    t = log.t
    files = []

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, np.abs(sig["e"][:, 0]), label="|e₁| (true state)")
    ax.plot(t, sig["e1_bound"], "--", label="bound from V ≤ [38]")
    ax.axhline(design.e1_final_bound, color="gray", lw=0.8, ls=":",
               label="guaranteed final |e₁|")
    _log_axes(ax, f"{design.name} / {rs.name}: tracking error", "|e₁|")
    files.append(_save(fig, out_dir / f"{stem}_error.png", plt))

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t[:-1], log.u, lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(design.spec.plant.input)
    ax.set_title("control input")
    ax.grid(True, alpha=0.3)
    files.append(_save(fig, out_dir / f"{stem}_u.png", plt))

    p = design.n_p
    fig, axes = plt.subplots(p, 1, figsize=(8, 2.0 * p + 0.5), sharex=True, squeeze=False)
    for i, name in enumerate(design.model.param_names):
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
    ax.plot(t, np.maximum(sig["V"], 1e-300), label="V_ξ")
    ax.plot(t, np.maximum(sig["bound"], 1e-300), "--", label="Theorem 3 bound [38]")
    _log_axes(ax, f"Lyapunov function (max ratio {result.metrics['V_over_bound_max']:.3g})")
    files.append(_save(fig, out_dir / f"{stem}_V.png", plt))
    return files


def comparison_plot(rows: list, out: Path) -> Path:
    """Bar-style plot of the comparison table: error, chatter and θ̂ error vs Γ scale."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    keys = [("rms_e1_after_transient", "RMS e₁ after transient"), ("rms_du", "RMS Δu"),
            ("theta_error_rms", "RMS ‖θ̂ − θ‖")]
    groups = sorted({(r["law"], r["noise"]) for r in rows})
    for ax, (key, title) in zip(axes, keys):
        for law, noise in groups:
            sel = sorted((r for r in rows if r["law"] == law and r["noise"] == noise),
                         key=lambda r: r["gamma_scale"])
            ax.plot([r["gamma_scale"] for r in sel], [r[key] for r in sel], "o-",
                    label=f"{law}{' + noise' if noise else ''}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("Γ scale")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    return _save(fig, out, plt)


def monte_carlo_plot(results: list, out: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    axes[0].hist([r.metrics["max_abs_e1_after_transient"] for r in results], bins=20)
    axes[0].set_title("max |e₁| after the transient")
    axes[1].hist([r.metrics["V_over_bound_max"] for r in results], bins=20)
    axes[1].axvline(1.05, color="r", ls="--", label="tolerance")
    axes[1].set_title("max V/bound per run")
    axes[1].legend()
    return _save(fig, out, plt)


def _save(fig, path: Path, plt) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
