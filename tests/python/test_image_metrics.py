"""Pixel-space fidelity metrics (surfsynth.image_metrics) on cases with known answers."""
import numpy as np
import pytest

from surfsynth import image_metrics as im


def smooth_noise(rng, size, channels=3, passes=3):
    """Blobs a few pixels across in [0.1, 0.9]: structure for the 7 x 7 patches to match."""
    img = rng.random((size, size, channels))
    for _ in range(passes):
        img = (img + np.roll(img, 1, 0) + np.roll(img, -1, 0) + np.roll(img, 1, 1) + np.roll(img, -1, 1)) / 5
    img = (img - img.min()) / (img.max() - img.min())
    return 0.1 + 0.8 * img


@pytest.fixture(scope="module")
def sample():
    return smooth_noise(np.random.default_rng(11), 48)


def test_w1_is_zero_against_itself_and_the_shift_for_a_shifted_image(sample):
    as_bytes = np.rint(sample * 255).astype(np.uint8)  # 25..230: a shift of 10 does not clip
    assert im.w1_histogram(as_bytes, as_bytes) == 0.0
    assert im.w1_histogram(as_bytes + np.uint8(10), as_bytes) == pytest.approx(10.0, abs=1e-9)
    assert im.w1_histogram(as_bytes, as_bytes + np.uint8(10)) == pytest.approx(10.0, abs=1e-9)
    # Floats in [0, 1] are read in 0..255 units too.
    assert im.w1_histogram(as_bytes / 255.0 + 10 / 255.0, as_bytes) == pytest.approx(10.0, abs=1e-9)


def test_w1_averages_the_channels_and_promotes_grey(sample):
    as_bytes = np.rint(sample * 255).astype(np.uint8)
    shifted = as_bytes.copy()
    shifted[:, :, 0] += 30  # only red moves: the mean over R, G, B is 10
    assert im.w1_histogram(shifted, as_bytes) == pytest.approx(10.0, abs=1e-9)
    grey = as_bytes[:, :, 1]
    assert im.w1_histogram(grey, np.repeat(grey[:, :, None], 3, axis=2)) == 0.0


def test_rotation_bank_holds_the_six_orientations_cropped_to_valid_pixels(sample):
    bank = im.rotation_bank(sample * 255)
    assert len(bank) == 6
    assert np.array_equal(bank[0], sample * 255)
    assert np.array_equal(bank[1], np.rot90(sample * 255))
    # 48 px rotated by 120 degrees: the largest inner square has side 1 + 47 / (cos 60 + sin 60) = 35.
    assert all(b.shape == (35, 35, 3) for b in bank[2:])
    # Bilinear values stay inside the sample's range: nothing was read from outside the image.
    for b in bank[2:]:
        assert b.min() >= 0.1 * 255 - 1e-9 and b.max() <= 0.9 * 255 + 1e-9


def test_rotation_by_90_degrees_through_the_bilinear_path_is_exact(rng):
    img = rng.random((9, 9, 3))
    assert np.allclose(im.rotate_valid(img, 90), np.rot90(img))


def test_nn7r_of_the_sample_against_itself_is_zero_and_all_copied(sample):
    distance, copied = im.nn7r(sample, sample, patches=300)
    assert distance == pytest.approx(0.0, abs=1e-6) and copied == 1.0


def test_a_rotated_sample_is_found_in_the_bank(sample):
    distance, copied = im.nn7r(np.rot90(sample), sample, patches=300)
    assert distance == pytest.approx(0.0, abs=1e-6) and copied == 1.0
    # A mirror image is not a rotation: it is not in the bank and scores clearly worse.
    mirrored, mirrored_copied = im.nn7r(sample[:, ::-1], sample, patches=300)
    assert mirrored > 2.0 and mirrored_copied < 0.5


def test_iid_noise_is_far_from_a_structured_sample_and_never_copied(sample, rng):
    noise = rng.random((64, 64, 3))
    distance, copied = im.nn7r(noise, sample, patches=300)
    assert distance > 30.0 and copied == 0.0


def test_nn7r_does_not_depend_on_threads_or_chunking(sample, rng):
    out = smooth_noise(rng, 40)
    one = im.nn7r(out, sample, patches=200, threads=1, chunk=256)
    two = im.nn7r(out, sample, patches=200, threads=2, chunk=1000)
    assert one == two


def test_band_ratios_are_one_against_itself_and_see_blur_and_noise(sample, rng):
    assert im.pixel_band_energies(sample, sample) == pytest.approx([1.0, 1.0, 1.0], abs=1e-12)
    blurred = (sample + np.roll(sample, 1, 0) + np.roll(sample, 1, 1) + np.roll(sample, (1, 1), (0, 1))) / 4
    assert im.pixel_band_energies(blurred, sample)[0] < 0.8
    noisy = np.clip(sample + rng.normal(0, 0.05, sample.shape), 0, 1)
    assert im.pixel_band_energies(noisy, sample)[0] > 1.25


def test_flat_protocol_scores_the_central_224_pixels(sample):
    tiles = np.tile(sample, (6, 6, 1))[:256, :256]
    framed = tiles.copy()
    framed[:16] = framed[-16:] = framed[:, :16] = framed[:, -16:] = 0.0  # outside the scored window
    s = im.flat_protocol_scores(framed, sample, patches=300)
    assert set(s) == {"w1", "nn7r", "copy_fraction", "band_ratios", "nn7r_by_scale", "repetition_entropy"}
    assert len(s["band_ratios"]) == 3 and len(s["nn7r_by_scale"]) == 3 and s["nn7r_by_scale"][0] == s["nn7r"]
    assert s == im.flat_protocol_scores(tiles, sample, patches=300), "the frame must not be scored"
    assert im.w1_histogram(framed, sample) > s["w1"] + 10
    assert s["copy_fraction"] > 0.5  # tile seams are not sample patches; the rest are copies
    with pytest.raises(ValueError, match="224"):
        im.flat_protocol_scores(sample, sample)


def test_matches_are_placed_in_the_sample_with_the_rotation_undone(rng):
    # Unique windows (noise), the output turned 90 and 120 degrees: every window is an exact copy, and
    # the sample pixel at the place found is the output pixel at the window's centre.
    noise = rng.random((40, 40, 3))
    for output, exact in ((np.rot90(noise), True), (im.rotate_valid(noise, 120), False)):
        rms, xy, at = im._nearest_patches(output, noise, patches=200)
        assert np.all(rms < 1e-6)
        found = noise[np.rint(xy[:, 1]).astype(int), np.rint(xy[:, 0]).astype(int)]
        centre = output[at[:, 1], at[:, 0]]
        if exact:  # a permutation of pixels: the very pixel
            assert np.allclose(xy, np.rint(xy)) and np.array_equal(found, centre)
        else:  # bilinear: where rotate_valid read the window's centre from
            t, r = np.deg2rad(120), (output.shape[0] - 1) / 2
            x, y = at[:, 0] - r, at[:, 1] - r
            expected = np.stack([np.cos(t) * x - np.sin(t) * y, np.sin(t) * x + np.cos(t) * y], axis=1) + 19.5
            assert np.allclose(xy, expected, atol=1e-9)


def test_repetition_entropy_sees_a_sample_drawn_on_unevenly(sample):
    tiled = np.tile(sample, (4, 4, 1))
    assert im.repetition_entropy(tiled, sample, patches=1000) > 0.95
    corner = np.tile(sample[:12, :12], (16, 16, 1))  # a sixteenth of the sample, everywhere
    assert im.repetition_entropy(corner, sample, patches=1000) < 0.75


def test_nn7r_by_scale_is_zero_for_the_sample_and_grows_with_coarse_repetition(sample):
    assert im.nn7r_by_scale(sample, sample, patches=300) == pytest.approx([0, 0, 0], abs=1e-9)
    big = smooth_noise(np.random.default_rng(5), 96)
    tiled = np.tile(big, (2, 2, 1))
    corner = np.tile(big[:24, :24], (8, 8, 1))
    a, b = im.nn7r_by_scale(tiled, big, patches=300), im.nn7r_by_scale(corner, big, patches=300)
    assert b[2] > a[2] and len(a) == 3
    assert im.box_downsample(big, 4).shape == (24, 24, 3)
    assert im.box_downsample(big, 4)[0, 0] == pytest.approx(big[:4, :4].mean(axis=(0, 1)))


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="output"):
        im.w1_histogram(np.zeros((4, 4, 5)), np.zeros((4, 4, 3)))
    with pytest.raises(TypeError, match="sample"):
        im.w1_histogram(np.zeros((4, 4, 3)), np.zeros((4, 4, 3), np.int32))
