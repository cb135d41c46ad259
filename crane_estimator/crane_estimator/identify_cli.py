"""``identify BAG [--plot FILE.png] [--json]`` — sway natural frequencies (both modes of a double pendulum),
damping, effective rope length and a planner recommendation from a rosbag2 with ``hook/imu`` (and ``cmd`` or
``joint_states``, used to find the free swing after the last move). See :mod:`crane_estimator.identify`.

Every answer comes with its quality (free-swing periods and amplitude, fit residual, PSD/fit agreement). Exit 0:
identified; 1: the bag cannot identify the mode (a shaped move left no swing, a closed loop never lets the load
swing freely, noise only...) — the reasons and what to record instead are printed, and ``--json`` prints
``"identified": false`` with them; 2: bad arguments or an unreadable bag."""
from __future__ import annotations

from crane_description.sigint import quiet_interrupt

with quiet_interrupt():  # Ctrl-C while the imports load: exit 130 without a traceback
    import argparse
    import json
    import math
    import sys

    from crane_description.cliutil import ensure_parent, fail, guard_pipe, interrupt_exits_130

    from .bags import read_bag
    from .identify import IdentificationError, IdentificationRefused, advice, identify, recommend

PROG = "identify"


def _plot(path, ident) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.5))
    for plane, p in ident.psd.items():
        ax.semilogy(ident.freqs_hz, p, label=f"sway rate {plane}-z plane", lw=1.2)
    for i, m in enumerate(ident.modes):
        ax.axvline(m.frequency_hz, color="C3", ls="--", lw=0.9)
        ax.annotate(f"mode {i + 1}: {m.frequency:.4f} rad/s ({m.frequency_hz:.4f} Hz), ζ = {m.damping:.4f}",
                    xy=(m.frequency_hz, max(p.max() for p in ident.psd.values())), xytext=(5, -15 - 14 * i),
                    textcoords="offset points", fontsize=8, color="C3")
    top = max(m.frequency_hz for m in ident.modes) if ident.modes else 1.0
    ax.set_xlim(0, max(2.5 * top, 1.5))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [(rad/s)²/Hz]")
    rec = ident.recommendation
    q = ident.quality
    quality = (f"\nquality: {q.periods:.1f} periods, amplitude {math.degrees(q.amplitude):.2f}°, fit leaves "
               f"{q.fit_residual:.1%}" + ("; trolley not held: ω above √(g/l)" if q.warnings else "")) if q else ""
    ax.set_title(f"Hook sway PSD (Welch) — l_eff = {ident.effective_rope_length:.3f} m; recommended "
                 f"{rec.get('method', '?')} at {rec.get('design_frequency', float('nan')):.4f} rad/s{quality}",
                 fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@interrupt_exits_130(PROG)
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("bag", help="rosbag2 folder (MCAP or sqlite3)")
    ap.add_argument("--plot", help="write the PSD with the identified peaks to this PNG")
    ap.add_argument("--json", action="store_true", help="print JSON")
    ap.add_argument("--imu-topic", help="Imu topic (default: the first sensor_msgs/Imu topic)")
    ap.add_argument("--modes", type=int, default=2, help="at most this many modes (default 2)")
    ap.add_argument("--gravity", type=float, default=9.81, help="m/s² for the effective rope length")
    ap.add_argument("--tolerance", type=float, default=0.05,
                    help="residual tolerance of the recommendation (fraction of the unshaped, default 0.05)")
    ap.add_argument("--band", type=float, default=0.1,
                    help="relative frequency band the recommendation must cover (default 0.1 = ±10 %%)")
    a = ap.parse_args(sys.argv[1:] if argv is None else argv)
    if not 1 <= a.modes <= 4:
        fail(f"--modes: must be 1..4; got {a.modes}", PROG)
    if not (math.isfinite(a.tolerance) and 0 < a.tolerance < 1):
        fail(f"--tolerance: must be in (0, 1); got {a.tolerance}", PROG)
    if not (math.isfinite(a.band) and 0 <= a.band < 0.9):
        fail(f"--band: must be in [0, 0.9); got {a.band}", PROG)
    if not (math.isfinite(a.gravity) and a.gravity > 0):
        fail(f"--gravity: must be > 0; got {a.gravity}", PROG)
    try:
        rec = read_bag(a.bag, a.imu_topic)
    except ValueError as exc:
        fail(str(exc), PROG)
    travel = [i for i, n in enumerate(rec.joint_names) if n in ("trolley", "bridge")]
    try:
        ident = identify(rec.imu_t, rec.gyro, rec.joint_t if travel else None,
                         rec.joint_pos[:, travel] if travel else None, a.gravity, a.modes,
                         cmd_t=rec.cmd_t if rec.cmd_t.size else None, cmd_u=rec.cmd_u if rec.cmd_t.size else None)
    except IdentificationRefused as exc:
        return _refuse(a, exc.problems, exc.advice, None)
    except IdentificationError as exc:
        fail(f"{a.bag}: {exc}", PROG)
    if not ident.ok:
        return _refuse(a, ident.quality.problems, advice(gravity=a.gravity), ident)
    ident.recommendation = recommend(ident.modes, a.tolerance, a.band)
    if a.plot:
        _plot(ensure_parent(a.plot, PROG), ident)
    q = ident.quality
    with guard_pipe():
        if a.json:
            print(json.dumps(_strict(ident.as_dict()), indent=1, allow_nan=False))
        else:
            print(f"{a.bag}: {rec.imu_topic}, {rec.imu_t.size} IMU samples at {ident.sample_rate:.1f} Hz; "
                  f"free swing {ident.segment[0]:.2f}-{ident.segment[1]:.2f} s ({q.segment_source}), "
                  f"{ident.plane}-z plane")
            for i, m in enumerate(ident.modes):
                print(f"mode {i + 1}: ω = {m.frequency:.5f} rad/s ({m.frequency_hz:.5f} Hz), ζ = {m.damping:.5f} "
                      f"(Welch peak {m.welch_frequency:.4f} rad/s)")
            print(f"effective rope length g/ω1² = {ident.effective_rope_length:.4f} m; fit residual "
                  f"{ident.fit_rms:.2e} rad/s")
            print(f"quality: {q.periods:.1f} periods of free swing ({q.free_swing_s:.1f} s), amplitude "
                  f"{math.degrees(q.amplitude):.2f}°, fit leaves {q.fit_residual:.1%} of the signal, PSD and fit "
                  f"agree within {q.psd_fit_agreement:.1%}")
            for d in q.dropped_modes:
                print(f"note: {d}")
            for w in q.warnings:
                print(f"warning: {w}")
            r = ident.recommendation
            print(f"recommendation: --method {r['method']} at {r['design_frequency']:.4f} rad/s "
                  f"(tolerance {r['residual_tolerance']:.0%}, band ±{r['band']:.0%})"
                  + (f", worst residual {r['worst_residual']:.1%}" if "worst_residual" in r else f"; {r.get('note')}"))
            if a.plot:
                print(f"plot: {a.plot}")
    return 0


def _strict(v):
    """nan/inf -> None (strict JSON)."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _strict(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_strict(x) for x in v]
    return v


def _refuse(a, problems: list[str], what: str, ident) -> int:
    """Exit 1: the bag cannot identify the mode — why, and what to record instead."""
    with guard_pipe():
        if a.json:
            out = {"identified": False, "bag": str(a.bag), "problems": problems, "record_instead": what}
            if ident is not None:
                out["quality"] = ident.quality.as_dict()
                out["rejected_natural_frequency"] = ident.modes[0].frequency if ident.modes else None
            print(json.dumps(_strict(out), indent=1, allow_nan=False))
    print(f"{PROG}: {a.bag}: cannot identify the sway mode: " + "; ".join(problems), file=sys.stderr)
    print(f"{PROG}: instead, {what}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
