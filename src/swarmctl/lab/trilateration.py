"""RSSI trilateration lab maths: path loss, noise models and the least-squares position estimate.

This re-creates the classroom exercise of the seed thesis (seed.md "§6.3 / App. B trilateration
lab"; thesis App. B.1-B.4): radios at known places hear a vehicle's packets, each converts the
received signal strength into a distance through the log-distance path-loss model, and the
position is where the distance spheres meet. Everything here is pure: randomness comes from an
injected ``numpy.random.Generator`` so a seed reproduces a run exactly, and no clock is read.

Interpretation of the thesis's parameters (App. B.4 Matlab code, not only its prose):

* The path loss is ``PL(d) = PL0 + 10·γ·log10(d/d0) + N`` (Eq. B.14), ``N`` the sum of a
  zero-mean Gaussian shadowing term (σ) and a Rayleigh multipath term with scale α
  (``raylrnd(7)``), both additive in dB.
* The "random walk, variance 0.7, step 0.2" is Eq. B.15, ``y(kΔ) = Σ x̃(jΔ)·Δ``: white noise
  drawn with ``normrnd(0, 0.7)`` - so 0.7 is a *standard deviation*, despite the variable name
  ``var_x_rw`` - each sample scaled by Δ = 0.2 and summed. The code adds one such walk per radio
  to that radio's path loss in dB ("3 Channel Random Walk Path Losses"), so the hovering
  vehicle's slow drift shows up as a slowly wandering loss on each channel while its nominal
  position stays put - which is why the thesis calls the radios' centroid the true location.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from swarmctl.errors import ConfigError

__all__ = [
    "SEED_RADIOS",
    "SEED_TRUE_POSITION",
    "LabConfig",
    "LabResult",
    "NoiseModel",
    "PathLossModel",
    "RandomWalk",
    "TrilaterationEstimate",
    "ranges_from_losses",
    "run_lab",
    "simulate_losses",
    "trilaterate",
]

FloatArray = npt.NDArray[np.float64]

#: The thesis's three radio positions in metres (§6.3, App. B.4 ``P1``, ``P2``, ``P3``).
SEED_RADIOS: tuple[tuple[float, float, float], ...] = (
    (0.0, -3.0, 2.0),
    (1.0, 1.0, 5.0),
    (-3.0, 1.0, 1.0),
)
#: The thesis's "true" location: the centroid of the three radios, [-0.6667, -0.3333, 2.6667].
SEED_TRUE_POSITION: tuple[float, float, float] = (-2.0 / 3.0, -1.0 / 3.0, 8.0 / 3.0)

#: Relative singular-value threshold below which the radios are taken to span fewer dimensions.
_RANK_TOLERANCE = 1e-9


@dataclass(frozen=True, slots=True)
class PathLossModel:
    """The log-distance path-loss model without noise (thesis Eq. B.14, defaults from App. B.4)."""

    reference_loss_db: float = -5.0
    reference_distance_m: float = 1.0
    exponent: float = 3.0

    def __post_init__(self) -> None:
        if self.reference_distance_m <= 0.0 or self.exponent <= 0.0:
            raise ConfigError(
                "path loss needs d0 > 0 and γ > 0, got "
                f"d0={self.reference_distance_m}, γ={self.exponent}"
            )

    def loss_db(self, distance_m: npt.ArrayLike) -> FloatArray:
        """Return the mean path loss in dB at each distance (metres, all > 0)."""
        distance = np.asarray(distance_m, dtype=np.float64)
        ratio = distance / self.reference_distance_m
        return self.reference_loss_db + 10.0 * self.exponent * np.log10(ratio)

    def distance_m(self, loss_db: npt.ArrayLike) -> FloatArray:
        """Invert :meth:`loss_db`: the distance at which the model loses ``loss_db`` dB."""
        loss = np.asarray(loss_db, dtype=np.float64)
        exponent = (loss - self.reference_loss_db) / (10.0 * self.exponent)
        return self.reference_distance_m * np.power(10.0, exponent)


@dataclass(frozen=True, slots=True)
class NoiseModel:
    """Additive dB noise: Gaussian shadow fading plus Rayleigh multipath fading (App. B.2)."""

    shadowing_std_db: float = 7.0
    multipath_scale_db: float = 7.0

    def __post_init__(self) -> None:
        if self.shadowing_std_db < 0.0 or self.multipath_scale_db < 0.0:
            raise ConfigError(
                "noise parameters must be >= 0, got "
                f"σ={self.shadowing_std_db}, α={self.multipath_scale_db}"
            )

    @property
    def mean_db(self) -> float:
        """Expected noise in dB: a Rayleigh(α) variable has mean α·√(π/2); shadowing has zero."""
        return self.multipath_scale_db * math.sqrt(math.pi / 2.0)

    def sample(self, rng: np.random.Generator, shape: tuple[int, ...]) -> FloatArray:
        """Draw noise of ``shape`` in dB from ``rng`` (shadowing first, then multipath)."""
        shadow = rng.normal(0.0, self.shadowing_std_db, size=shape)
        multipath = rng.rayleigh(self.multipath_scale_db, size=shape)
        return np.asarray(shadow + multipath, dtype=np.float64)


@dataclass(frozen=True, slots=True)
class RandomWalk:
    """The thesis's Riemann-sum random walk ``y(kΔ) = Σ x̃(jΔ)·Δ`` (Eq. B.15), in dB per channel.

    ``noise_std`` is the standard deviation of the white noise ``x̃`` (the thesis's 0.7, passed to
    ``normrnd`` as a standard deviation) and ``step`` is Δ (0.2), so each sample moves the walk
    by a N(0, (0.7·0.2)²) increment and after ``k`` samples its spread is 0.14·√k dB.
    """

    noise_std: float = 0.7
    step: float = 0.2

    def __post_init__(self) -> None:
        if self.noise_std < 0.0 or self.step < 0.0:
            raise ConfigError(f"random walk needs std, Δ >= 0, got {self.noise_std}, {self.step}")

    def sample(self, rng: np.random.Generator, samples: int, channels: int) -> FloatArray:
        """Return ``samples`` × ``channels`` walk values; each channel starts from zero."""
        increments = rng.normal(0.0, self.noise_std, size=(samples, channels)) * self.step
        return np.asarray(np.cumsum(increments, axis=0), dtype=np.float64)


@dataclass(frozen=True, slots=True)
class TrilaterationEstimate:
    """A position estimate, the mirror-image candidate it was chosen over, and its fit."""

    position: FloatArray
    #: The other intersection when the radios are coplanar (thesis Eq. B.13's ∓z), else None.
    mirror: FloatArray | None
    #: Root-mean-square range residual in metres, ``|p - radio| - range``.
    rms_residual_m: float
    #: False when the coplanar spheres did not meet and the out-of-plane part was clamped to 0.
    spheres_intersect: bool


def _as_points(radios: npt.ArrayLike, ranges: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    points = np.asarray(radios, dtype=np.float64)
    distances = np.asarray(ranges, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 3:
        raise ConfigError(f"need at least 3 radio positions of shape (n, 3), got {points.shape}")
    if distances.shape != (points.shape[0],):
        raise ConfigError(f"need one range per radio, {points.shape[0]} != {distances.shape}")
    return points, distances


def _rms_residual(radios: FloatArray, ranges: FloatArray, position: FloatArray) -> float:
    residual = np.linalg.norm(position - radios, axis=1) - ranges
    return float(np.sqrt(np.mean(residual**2)))


def _gauss_newton(
    radios: FloatArray, ranges: FloatArray, start: FloatArray, iterations: int
) -> FloatArray:
    """Minimise Σ(|p - radio| - range)² from ``start`` by damped Gauss-Newton.

    A step is only taken if it lowers the cost (halving it up to 30 times otherwise): near the
    radio plane the Jacobian is almost singular and a full step can overshoot by kilometres.
    """
    position = start.copy()
    cost = _rms_residual(radios, ranges, position)
    for _ in range(iterations):
        offsets = position - radios
        norms = np.linalg.norm(offsets, axis=1)
        if np.any(norms == 0.0):
            break
        jacobian = offsets / norms[:, None]
        step, *_ = np.linalg.lstsq(jacobian, ranges - norms, rcond=None)
        for _ in range(30):
            trial_cost = _rms_residual(radios, ranges, position + step)
            if trial_cost <= cost:
                break
            step = 0.5 * step
        else:
            break
        position, cost = position + step, trial_cost
        if float(np.linalg.norm(step)) < 1e-13:
            break
    return position


def trilaterate(
    radios: npt.ArrayLike,
    ranges: npt.ArrayLike,
    *,
    refine: bool = True,
    iterations: int = 50,
) -> TrilaterationEstimate:
    """Estimate the point at distance ``ranges[i]`` from each radio ``radios[i]`` (metres).

    Subtracting the mean sphere equation from each ``|p - a_i|² = r_i²`` cancels ``|p|²`` and
    leaves a linear system (the general form of thesis Eq. B.4/B.6) solved by least squares.
    With four or more radios spanning 3-D that is the answer. Three radios (or any coplanar set)
    only fix the point's projection onto their plane; the height above the plane follows from
    the sphere equations, ``h² = mean(r_i² - |q - a_i|²)`` (Eq. B.5), which gives two mirror
    solutions - we keep the one with the larger world z, as the thesis keeps +z because the
    ground is z = 0. When the spheres miss each other (h² < 0) h is clamped to 0, the same as
    the thesis taking the real part. ``refine`` then runs Gauss-Newton on the range residuals.
    """
    points, distances = _as_points(radios, ranges)
    centroid = points.mean(axis=0)
    centred = points - centroid
    _, singular, basis = np.linalg.svd(centred)
    rank = int(np.sum(singular > _RANK_TOLERANCE * max(float(singular[0]), 1e-300)))
    if rank < 2:
        raise ConfigError("radios are collinear (or coincide): their spheres meet in a circle")
    squared_norms = np.sum(centred**2, axis=1)
    rhs = 0.5 * (squared_norms - distances**2 - squared_norms.mean() + np.mean(distances**2))
    in_span, *_ = np.linalg.lstsq(centred, rhs, rcond=None)
    mirror: FloatArray | None = None
    intersect = True
    if rank == 3:
        candidate = centroid + in_span
    else:
        normal = basis[2]
        height_squared = float(np.mean(distances**2 - np.sum((in_span - centred) ** 2, axis=1)))
        intersect = height_squared >= 0.0
        height = math.sqrt(max(height_squared, 0.0))
        above, below = centroid + in_span + height * normal, centroid + in_span - height * normal
        candidate, mirror = (above, below) if above[2] >= below[2] else (below, above)
    if refine:
        candidate = _gauss_newton(points, distances, candidate, iterations)
    return TrilaterationEstimate(
        position=candidate,
        mirror=mirror,
        rms_residual_m=_rms_residual(points, distances, candidate),
        spheres_intersect=intersect,
    )


def simulate_losses(
    rng: np.random.Generator,
    radios: npt.ArrayLike,
    position: npt.ArrayLike,
    samples: int,
    path_loss: PathLossModel,
    noise: NoiseModel,
    walk: RandomWalk,
) -> FloatArray:
    """Simulate ``samples`` noisy path losses (dB) per radio: model + walk + fading (App. B.4).

    Randomness is drawn in a fixed order - walk, then noise - so a seed pins the whole run.
    """
    points = np.asarray(radios, dtype=np.float64)
    if samples < 1:
        raise ConfigError(f"need at least one sample per radio, got {samples}")
    true_ranges = np.linalg.norm(points - np.asarray(position, dtype=np.float64), axis=1)
    drift = walk.sample(rng, samples, points.shape[0])
    fading = noise.sample(rng, (samples, points.shape[0]))
    return np.asarray(path_loss.loss_db(true_ranges)[None, :] + drift + fading, dtype=np.float64)


def ranges_from_losses(
    losses_db: npt.ArrayLike, path_loss: PathLossModel, noise: NoiseModel
) -> FloatArray:
    """Average each radio's losses (column) in dB, remove the expected noise, invert to metres.

    Averaging in dB matches the model's log-normal shadowing, so the inversion is unbiased in
    log-distance; subtracting the Rayleigh mean α·√(π/2) removes the multipath bias. (The thesis
    instead subtracted a fresh noise draw, which has the right mean but doubles the variance.)
    """
    losses = np.asarray(losses_db, dtype=np.float64)
    return path_loss.distance_m(losses.mean(axis=0) - noise.mean_db)


@dataclass(frozen=True, slots=True)
class LabConfig:
    """One run of the exercise; the defaults are the thesis's case (App. B.4)."""

    radios: tuple[tuple[float, float, float], ...] = SEED_RADIOS
    true_position: tuple[float, float, float] = SEED_TRUE_POSITION
    samples: int = 100
    path_loss: PathLossModel = PathLossModel()
    #: The model the estimator assumes; None means it knows the true one (try a γ mismatch).
    assumed_path_loss: PathLossModel | None = None
    noise: NoiseModel = NoiseModel()
    walk: RandomWalk = RandomWalk()
    refine: bool = True


@dataclass(frozen=True, slots=True)
class LabResult:
    """What one run produced: the ranges, the estimate and how far it is from the truth."""

    true_position: FloatArray
    true_ranges_m: FloatArray
    measured_ranges_m: FloatArray
    estimate: TrilaterationEstimate

    @property
    def error_vector_m(self) -> FloatArray:
        """Estimate minus truth, per axis, in metres."""
        return np.asarray(self.estimate.position - self.true_position, dtype=np.float64)

    @property
    def error_m(self) -> float:
        """Euclidean distance between the estimate and the truth in metres."""
        return float(np.linalg.norm(self.error_vector_m))

    @property
    def worst_axis_error_m(self) -> float:
        """Largest per-axis error: the thesis's "±0.227 m at worst" is this (its y error)."""
        return float(np.max(np.abs(self.error_vector_m)))


def run_lab(config: LabConfig, rng: np.random.Generator) -> LabResult:
    """Simulate the losses, invert them to ranges and trilaterate, all from ``rng``."""
    radios = np.asarray(config.radios, dtype=np.float64)
    truth = np.asarray(config.true_position, dtype=np.float64)
    losses = simulate_losses(
        rng, radios, truth, config.samples, config.path_loss, config.noise, config.walk
    )
    assumed = config.assumed_path_loss or config.path_loss
    measured = ranges_from_losses(losses, assumed, config.noise)
    return LabResult(
        true_position=truth,
        true_ranges_m=np.linalg.norm(radios - truth, axis=1),
        measured_ranges_m=measured,
        estimate=trilaterate(radios, measured, refine=config.refine),
    )
