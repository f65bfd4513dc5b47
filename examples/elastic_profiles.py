"""Elastic response profiles for the paper's table 1, GG at alpha = 0 (the README example).

    .venv/bin/python examples/elastic_profiles.py [OUT.png]

G/E1 = 0.403, E2/E1 = 0.80, nu21 = 0.20, tau = 93 degrees; bottom profiles (depth 1) of
sigma_nn, sigma_tn, sigma_tt (units F0/h) against t/h, for theta = 0 and -60 degrees.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from incline.elastic import moduli_inverse, response_profiles  # noqa: E402


def main(out="elastic_profiles.png"):
    m = moduli_inverse(G_over_E1=0.403, E2_over_E1=0.80, nu21=0.20)   # -> R, T, nu21
    t = np.linspace(-3.0, 3.0, 121)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    for ax, theta in zip(axes, (0.0, -60.0)):
        p = response_profiles(t, tau=93.0, theta=theta, depth=1.0, **m)
        for comp, style in (("nn", "-"), ("tn", "--"), ("tt", ":")):
            ax.plot(t, p[comp], style, label=rf"$\sigma_{{{comp}}}\,h/F_0$")
        ax.axhline(0.0, color="0.7", lw=0.5)
        ax.set_title(rf"GG, $\alpha=0$: $\tau=93^\circ$, $\theta={theta:g}^\circ$")
        ax.set_xlabel("$t/h$")
    axes[0].legend(frameon=False)
    fig.suptitle(f"R = {m['R']:.3f}, T = {m['T']:.2f}, nu21 = {m['nu21']:.2f} (bottom, n = h)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
