"""The trilateration lab's maths: exact recovery, path-loss inversion, noise models, pinned seed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmctl.errors import ConfigError
from swarmctl.lab import (
    SEED_RADIOS,
    SEED_TRUE_POSITION,
    LabConfig,
    NoiseModel,
    PathLossModel,
    RandomWalk,
    ranges_from_losses,
    run_lab,
    trilaterate,
)

FOUR_RADIOS = ((0.0, -3.0, 2.0), (1.0, 1.0, 5.0), (-3.0, 1.0, 1.0), (2.0, -1.0, -1.0))


def _ranges(radios: object, point: object) -> np.ndarray:
    return np.linalg.norm(np.asarray(radios, dtype=float) - np.asarray(point, dtype=float), axis=1)


@pytest.mark.parametrize("refine", [False, True])
@pytest.mark.parametrize("point", [(0.3, -0.4, 4.2), (1.5, 2.0, 7.0), (-2.0, -1.0, 3.5)])
def test_three_radios_recover_a_noiseless_point_above_their_plane(
    point: tuple[float, float, float], refine: bool
) -> None:
    estimate = trilaterate(SEED_RADIOS, _ranges(SEED_RADIOS, point), refine=refine)
    np.testing.assert_allclose(estimate.position, point, atol=1e-9)
    assert estimate.spheres_intersect
    assert estimate.mirror is not None
    assert estimate.mirror[2] < estimate.position[2]
    assert estimate.rms_residual_m < 1e-9


@pytest.mark.parametrize("refine", [False, True])
def test_four_radios_recover_a_noiseless_point_by_linear_least_squares(refine: bool) -> None:
    point = (-0.7, 0.2, 1.3)
    estimate = trilaterate(FOUR_RADIOS, _ranges(FOUR_RADIOS, point), refine=refine)
    np.testing.assert_allclose(estimate.position, point, atol=1e-9)
    assert estimate.mirror is None


def test_the_seed_centroid_lies_in_the_radio_plane_and_is_still_recovered() -> None:
    estimate = trilaterate(SEED_RADIOS, _ranges(SEED_RADIOS, SEED_TRUE_POSITION))
    np.testing.assert_allclose(estimate.position, SEED_TRUE_POSITION, atol=1e-7)


def test_gauss_newton_lowers_the_residual_of_inconsistent_ranges() -> None:
    ranges = _ranges(FOUR_RADIOS, (0.1, 0.2, 1.0)) * np.array([1.1, 0.9, 1.05, 0.97])
    linear = trilaterate(FOUR_RADIOS, ranges, refine=False)
    refined = trilaterate(FOUR_RADIOS, ranges, refine=True)
    assert refined.rms_residual_m < linear.rms_residual_m


def test_equal_short_ranges_give_the_circumcentre_which_is_the_thesis_estimate() -> None:
    # The thesis's radii never depended on the vehicle (App. B.4): equal mean radii put the
    # unrefined estimate on the radio triangle's circumcentre, the number it reports.
    estimate = trilaterate(SEED_RADIOS, [0.75, 0.75, 0.75], refine=False)
    assert not estimate.spheres_intersect
    np.testing.assert_allclose(estimate.position, (-13 / 18, -1 / 9, 49 / 18), atol=1e-12)
    np.testing.assert_allclose(estimate.position, (-0.7264, -0.106, 2.7190), atol=0.006)


def test_collinear_radios_are_rejected() -> None:
    with pytest.raises(ConfigError, match="collinear"):
        trilaterate([(0, 0, 0), (1, 1, 1), (2, 2, 2)], [1.0, 1.0, 1.0])


def test_ranges_must_match_radios() -> None:
    with pytest.raises(ConfigError, match="one range per radio"):
        trilaterate(SEED_RADIOS, [1.0, 2.0])


def test_path_loss_follows_the_log_distance_model() -> None:
    model = PathLossModel()
    np.testing.assert_allclose(model.loss_db([1.0, 10.0, 100.0]), [-5.0, 25.0, 55.0])


@pytest.mark.parametrize(("pl0", "d0", "gamma"), [(-5.0, 1.0, 3.0), (40.0, 2.0, 2.2)])
def test_path_loss_inversion_round_trips(pl0: float, d0: float, gamma: float) -> None:
    model = PathLossModel(reference_loss_db=pl0, reference_distance_m=d0, exponent=gamma)
    distances = np.array([0.05, 0.5, 1.0, 3.1623, 42.0])
    np.testing.assert_allclose(model.distance_m(model.loss_db(distances)), distances, rtol=1e-12)


def test_invalid_path_loss_model_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="γ > 0"):
        PathLossModel(exponent=0.0)


def test_noise_model_has_the_gaussian_plus_rayleigh_moments() -> None:
    noise = NoiseModel()
    samples = noise.sample(np.random.default_rng(1), (200_000,))
    assert noise.mean_db == pytest.approx(7.0 * math.sqrt(math.pi / 2))
    assert samples.mean() == pytest.approx(noise.mean_db, abs=0.05)
    rayleigh_variance = (4 - math.pi) / 2 * 49.0
    assert samples.var() == pytest.approx(49.0 + rayleigh_variance, rel=0.02)


def test_random_walk_spread_grows_as_step_times_std_times_root_k() -> None:
    walks = RandomWalk().sample(np.random.default_rng(2), samples=400, channels=5000)
    assert walks.shape == (400, 5000)
    assert walks[0].std() == pytest.approx(0.14, rel=0.05)
    assert walks[-1].std() == pytest.approx(0.14 * math.sqrt(400), rel=0.05)
    assert abs(walks[-1].mean()) < 0.1


def test_noiseless_losses_invert_to_the_true_ranges() -> None:
    silent = NoiseModel(shadowing_std_db=0.0, multipath_scale_db=0.0)
    config = LabConfig(noise=silent, walk=RandomWalk(noise_std=0.0), samples=3)
    result = run_lab(config, np.random.default_rng(0))
    np.testing.assert_allclose(result.measured_ranges_m, result.true_ranges_m, rtol=1e-12)
    assert result.error_m < 1e-6


def test_the_rayleigh_mean_is_removed_before_inversion() -> None:
    noise = NoiseModel(shadowing_std_db=0.0, multipath_scale_db=7.0)
    model = PathLossModel()
    losses = model.loss_db([[2.0, 3.0]]) + noise.mean_db
    np.testing.assert_allclose(ranges_from_losses(losses, model, noise), [2.0, 3.0])


def test_seed_case_is_pinned_for_the_default_seed() -> None:
    # The numbers tools/trilateration.py prints for its default seed (the thesis's case).
    result = run_lab(LabConfig(), np.random.default_rng(14524))
    np.testing.assert_allclose(result.measured_ranges_m, [3.0568, 3.0583, 3.0434], atol=1e-4)
    np.testing.assert_allclose(result.estimate.position, [-0.7284, -0.1091, 2.7170], atol=1e-4)
    assert result.error_m == pytest.approx(0.2380, abs=1e-4)
    assert result.worst_axis_error_m == pytest.approx(0.2243, abs=1e-4)
    thesis_estimate = np.array([-0.7264, -0.106, 2.7190])
    assert np.linalg.norm(result.estimate.position - thesis_estimate) < 0.005


def test_seed_seven_is_pinned() -> None:
    result = run_lab(LabConfig(), np.random.default_rng(7))
    np.testing.assert_allclose(result.estimate.position, [-0.7064, -0.7034, 2.4419], atol=1e-4)
    assert result.error_m == pytest.approx(0.4348, abs=1e-4)


def test_more_samples_without_drift_shrink_the_error() -> None:
    def median_error(samples: int) -> float:
        config = LabConfig(samples=samples, walk=RandomWalk(noise_std=0.0))
        errors = [run_lab(config, np.random.default_rng(s)).error_m for s in range(200)]
        return float(np.median(errors))

    assert median_error(1000) < 0.5 * median_error(10)
