"""The flutter boundary's plots: the flutter speed index and the frequency ratio against Mach, with
the experiment's points when the case lists them."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from . import save_figure  # noqa: E402

__all__ = ["boundary"]


def boundary(result: dict, path: Path) -> None:
    """boundary.png: V_f and w_f / w_alpha against Mach (ARMA, and the experiment)."""
    points = [p for p in result["points"] if p.get("flutter_speed_index") is not None]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    mach = [p["mach"] for p in points]
    top.plot(mach, [p["flutter_speed_index"] for p in points], "o-", label="ARMA (surrogate scaled in velocity)")
    bottom.plot(mach, [p["frequency_ratio"] for p in points], "o-")
    for axis, key in ((top, "flutter_speed_index_interval"), (bottom, "frequency_ratio_interval")):
        banded = [p for p in points if p.get(key) is not None]  # issue 32: the 95% intervals (delta)
        if banded:
            axis.fill_between([p["mach"] for p in banded], [p[key]["delta"][0] for p in banded],
                              [p[key]["delta"][1] for p in banded], color="C0", alpha=0.25, lw=0,
                              label="95% interval (ARX parameters' variance, delta)" if axis is top else None)
            axis.vlines([p["mach"] for p in banded], [p[key]["delta"][0] for p in banded],
                        [p[key]["delta"][1] for p in banded], color="C0", lw=2)
    experiment = result.get("experiment")
    if experiment:
        label = f"experiment ({experiment['source']})" if experiment.get("source") else "experiment"
        if experiment.get("flutter_speed_index"):
            top.plot(experiment["mach"], experiment["flutter_speed_index"], "ks", mfc="none", label=label)
        if experiment.get("frequency_ratio"):
            bottom.plot(experiment["mach"], experiment["frequency_ratio"], "ks", mfc="none")
    top.set_ylabel("flutter speed index $V_f$")
    bottom.set_ylabel(r"$\omega_f / \omega_\alpha$")
    bottom.set_xlabel("Mach number")
    top.set_title(f"{result['case']}: flutter boundary")
    top.legend(fontsize=8, loc="lower left")  # the dip and the high subsonic points leave that corner free
    for axis in (top, bottom):
        axis.grid(alpha=0.3)
    save_figure(fig, path)
