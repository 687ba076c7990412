"""Run the seed thesis's RSSI trilateration lab: simulate, estimate, print the error, plot.

The classroom exercise of seed.md "§6.3 / App. B" (handout: docs/trilateration.md). Three radios
hear a vehicle hovering at their centroid; each path loss follows the log-distance model plus
Gaussian shadowing, Rayleigh multipath and a slow random-walk drift; every radio averages
``--samples`` packets, inverts the mean loss to a distance, and the position is the least-squares
intersection of the spheres. ``--sweep N`` repeats the run over N seeds and prints the error
distribution; ``--plot FILE.png`` draws the spheres, the truth and the estimate (matplotlib, Agg).
The default seed is the one whose estimate lands on the thesis's (see the handout).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from swarmctl.errors import ConfigError
from swarmctl.lab import (
    SEED_RADIOS,
    SEED_TRUE_POSITION,
    LabConfig,
    LabResult,
    NoiseModel,
    PathLossModel,
    RandomWalk,
    run_lab,
)

#: The thesis's reported estimate and error (§6.3 "Lab Results Example").
THESIS_ESTIMATE = (-0.7264, -0.106, 2.7190)
THESIS_ERROR_M = 0.227
#: The seed whose run reproduces the thesis's estimate to 4 mm (found by searching 20 000 seeds).
DEFAULT_SEED = 14524


def _vector(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected x,y,z in metres, got {text!r}")
    try:
        x, y, z = (float(part) for part in parts)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected numbers in x,y,z, got {text!r}") from exc
    return (x, y, z)


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser; the defaults are the thesis's parameters."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add = parser.add_argument
    add("--seed", type=int, default=DEFAULT_SEED, help=f"random seed (default {DEFAULT_SEED})")
    add("--samples", type=int, default=100, help="packets averaged per radio (default 100)")
    add(
        "--radio",
        type=_vector,
        action="append",
        metavar="X,Y,Z",
        help="radio position (m); repeat for each radio (default: the thesis's three)",
    )
    add("--true", type=_vector, metavar="X,Y,Z", help="vehicle position (default: centroid)")
    add("--gamma", type=float, default=3.0, help="true path-loss exponent γ (default 3)")
    add("--assumed-gamma", type=float, help="γ the estimator assumes (default: the true γ)")
    add("--pl0", type=float, default=-5.0, help="path loss at d0 in dB (default -5)")
    add("--sigma", type=float, default=7.0, help="shadowing std in dB (default 7)")
    add("--alpha", type=float, default=7.0, help="Rayleigh multipath scale in dB (default 7)")
    add("--walk-std", type=float, default=0.7, help="random-walk white-noise std (default 0.7)")
    add("--walk-step", type=float, default=0.2, help="random-walk step Δ (default 0.2)")
    add("--no-refine", action="store_true", help="skip the Gauss-Newton refinement")
    add("--sweep", type=int, metavar="N", help="run N seeds from --seed and print statistics")
    add("--plot", type=Path, metavar="FILE.png", help="write a 3-D plot of the run")
    return parser


def config_from(args: argparse.Namespace) -> LabConfig:
    """Translate parsed options into a :class:`LabConfig`."""
    radios = tuple(args.radio) if args.radio else SEED_RADIOS
    truth = args.true or tuple(float(v) for v in np.mean(np.asarray(radios), axis=0))
    true_model = PathLossModel(reference_loss_db=args.pl0, exponent=args.gamma)
    assumed = None
    if args.assumed_gamma is not None:
        assumed = PathLossModel(reference_loss_db=args.pl0, exponent=args.assumed_gamma)
    return LabConfig(
        radios=radios,
        true_position=truth,
        samples=args.samples,
        path_loss=true_model,
        assumed_path_loss=assumed,
        noise=NoiseModel(shadowing_std_db=args.sigma, multipath_scale_db=args.alpha),
        walk=RandomWalk(noise_std=args.walk_std, step=args.walk_step),
        refine=not args.no_refine,
    )


def _fmt(values: object) -> str:
    return "[" + ", ".join(f"{v:.4f}" for v in np.asarray(values, dtype=float)) + "]"


def report(result: LabResult, seed: int, config: LabConfig) -> str:
    """Format one run the way the thesis reports its lab result, with its numbers alongside."""
    estimate = result.estimate
    lines = [
        f"seed {seed}, {config.samples} samples per radio, {len(config.radios)} radios",
        f"true ranges     {_fmt(result.true_ranges_m)} m",
        f"measured ranges {_fmt(result.measured_ranges_m)} m",
        f"true position   {_fmt(result.true_position)} m",
        f"estimate        {_fmt(estimate.position)} m"
        + ("" if estimate.spheres_intersect else "  (spheres do not meet: height clamped to 0)"),
        f"error           {result.error_m:.4f} m (worst axis ±{result.worst_axis_error_m:.4f} m)",
    ]
    if config.radios == SEED_RADIOS and config.true_position == SEED_TRUE_POSITION:
        lines.append(
            f"thesis          estimate {_fmt(THESIS_ESTIMATE)} m, error ±{THESIS_ERROR_M} m"
        )
    return "\n".join(lines)


def sweep(config: LabConfig, first_seed: int, count: int) -> str:
    """Run ``count`` seeds and summarise the error distribution (mean, median, percentiles)."""
    errors = np.array(
        [run_lab(config, np.random.default_rng(first_seed + k)).error_m for k in range(count)]
    )
    p10, p50, p90 = np.percentile(errors, [10, 50, 90])
    within = float(np.mean(errors <= THESIS_ERROR_M))
    return (
        f"{count} seeds from {first_seed}: error mean {errors.mean():.3f} m, median {p50:.3f} m, "
        f"p10 {p10:.3f} m, p90 {p90:.3f} m, max {errors.max():.3f} m; "
        f"{within:.0%} within {THESIS_ERROR_M} m"
    )


def plot(result: LabResult, config: LabConfig, path: Path) -> None:
    """Draw radios, their range spheres (wireframes), the truth and the estimate to a PNG."""
    import matplotlib as mpl

    mpl.use("Agg")
    import matplotlib.pyplot as plt

    figure = plt.figure(figsize=(7, 6))
    axes = figure.add_subplot(projection="3d")
    u, v = np.mgrid[0 : 2 * np.pi : 24j, 0 : np.pi : 12j]
    radios = np.asarray(config.radios, dtype=float)
    for index, (centre, radius) in enumerate(zip(radios, result.measured_ranges_m, strict=True)):
        colour = f"C{index}"
        axes.plot_wireframe(
            centre[0] + radius * np.cos(u) * np.sin(v),
            centre[1] + radius * np.sin(u) * np.sin(v),
            centre[2] + radius * np.cos(v),
            color=colour,
            linewidth=0.3,
            alpha=0.5,
        )
        axes.scatter(*centre, color=colour, marker="^", s=60, label=f"radio {index + 1}")
    axes.scatter(*result.true_position, color="k", marker="o", s=60, label="true position")
    axes.scatter(*result.estimate.position, color="m", marker="x", s=80, label="estimate")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_zlabel("z (m)")
    axes.set_title(f"RSSI trilateration: error {result.error_m:.3f} m")
    axes.legend(loc="upper left", fontsize="small")
    figure.savefig(path, dpi=100)
    plt.close(figure)


def main(argv: list[str] | None = None) -> int:
    """Run the lab once (or ``--sweep`` times), print the result; return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.sweep is not None and args.sweep < 1:
        parser.error("--sweep needs at least one seed")
    try:
        config = config_from(args)
        if args.sweep is not None:
            print(sweep(config, args.seed, args.sweep))
            return 0
        result = run_lab(config, np.random.default_rng(args.seed))
    except ConfigError as exc:
        print(f"trilateration: {exc}", file=sys.stderr)
        return 2
    print(report(result, args.seed, config))
    if args.plot is not None:
        plot(result, config, args.plot)
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
