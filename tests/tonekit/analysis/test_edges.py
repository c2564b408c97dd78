"""Edges and high-frequency energy: Canny density, Laplacian variance, masked DoG energy."""

import cv2
import numpy as np
from numpy.testing import assert_allclose

from tonekit.analysis import (
    dog_energy,
    dog_map,
    edge_density,
    edge_map,
    laplacian_variance,
)


def test_step_edge_found_flat_has_none():
    step = np.zeros((32, 32), np.float32)
    step[:, 16:] = 1
    edges = edge_map(step)
    assert edges[:, 15:17].any(axis=1).all()
    assert not edges[:, :12].any() and not edges[:, 20:].any()
    assert edge_density(np.full((32, 32), 0.4, np.float32)) == 0.0


def test_edge_threshold_is_in_luma_steps():
    weak = np.zeros((32, 32), np.float32)
    weak[:, 16:] = 0.1  # a step of 0.1 in grey level
    assert edge_density(weak, low=0.05, high=0.08) > 0
    assert edge_density(weak, low=0.15, high=0.3) == 0


def test_edge_density_counts_inside_mask():
    stripes = np.zeros((40, 40), np.float32)
    stripes[:, ::8] = 1.0
    mask = np.zeros((40, 40), bool)
    mask[:, 20:] = True
    assert_allclose(edge_density(stripes, mask=mask), edge_map(stripes)[:, 20:].mean())


def test_high_frequency_energy_orders_noise_above_smooth():
    rng = np.random.default_rng(0)
    noise = rng.random((64, 64)).astype(np.float32)
    smooth = cv2.GaussianBlur(noise, (0, 0), 4)
    assert laplacian_variance(noise) > 10 * laplacian_variance(smooth)
    assert dog_energy(noise) > 10 * dog_energy(smooth)
    assert laplacian_variance(np.full((8, 8), 0.5, np.float32)) == 0.0


def test_masked_energy_ignores_the_silhouette():
    img = np.ones((64, 64), np.float32)
    yy, xx = np.mgrid[:64, :64]
    disc = np.hypot(xx - 32, yy - 32) < 20
    img[disc] = 0.3  # a flat object on white
    assert dog_energy(img, mask=disc) < 1e-10
    assert laplacian_variance(img, mask=disc) < 1e-10
    assert dog_energy(img) > 1e-4  # without the mask the outline is energy
    assert np.all(dog_map(img, mask=disc)[~disc] == 0)


def test_dog_energy_rises_with_finer_texture():
    rng = np.random.default_rng(1)
    noise = rng.random((96, 96)).astype(np.float32)
    energies = [dog_energy(cv2.GaussianBlur(noise, (0, 0), s)) for s in (0.5, 1.0, 2.0, 4.0)]
    assert all(a > b for a, b in zip(energies, energies[1:], strict=False))
