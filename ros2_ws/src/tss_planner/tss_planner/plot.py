"""PNG plot of a deployment profile (matplotlib, Agg backend; no display needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tss_common.profile import Profile


def plot_profile(result_or_profile, path, title: str | None = None) -> Path:
    """Draw length, pay-out velocity, tension, in-plane angle and the relative path.

    Parameters
    ----------
    result_or_profile : PlanResult or Profile
    path : str or Path
        PNG file to write.
    title : str, optional
        Figure title; default from the profile metadata.

    Returns
    -------
    Path
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    profile = getattr(result_or_profile, "profile", result_or_profile)
    if not isinstance(profile, Profile):
        raise ValueError("there is no profile to plot (the plan failed)")
    p = profile
    meta = p.metadata
    if title is None:
        title = (f"{meta.get('objective', '')} profile, scenario {meta.get('scenario', '')}, "
                 f"cost {meta.get('cost', float('nan')):.5g}")
    fig, axes = plt.subplots(3, 2, figsize=(11, 9))
    ax = axes.ravel()
    ax[0].plot(p.t, p.length)
    ax[0].set_ylabel("length L [m]")
    ax[1].plot(p.t, p.velocity)
    ax[1].set_ylabel("pay-out velocity L' [m/s]")
    ax[2].plot(p.t, p.tension)
    for key in ("tension_min_n", "tension_max_n"):  # the bounds, where the metadata has them
        try:
            ax[2].axhline(float(meta[key]), color="gray", linestyle="--", linewidth=0.8)
        except (KeyError, TypeError, ValueError):
            pass
    ax[2].set_ylabel("tension T [N] (dashed: bounds)")
    ax[3].plot(p.t, p.acceleration)
    ax[3].set_ylabel("L'' [m/s$^2$]")
    ax[4].plot(p.t, np.degrees(p.theta))
    ax[4].set_ylabel("in-plane angle [deg]")
    for a in ax[:5]:
        a.set_xlabel("t [s]")
        a.grid(True, alpha=0.3)
    ax[5].plot(p.length * np.sin(p.theta), p.length * np.cos(p.theta))
    ax[5].set_xlabel("x (flight direction) [m]")
    ax[5].set_ylabel("z (nadir) [m]")
    ax[5].invert_yaxis()
    ax[5].set_aspect("equal", adjustable="datalim")
    ax[5].grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
