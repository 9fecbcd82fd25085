"""The simulator's physics: atmosphere, cloud spectra, optics and sensor, turns and distractors."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from foveacl.sim.atmosphere import transmission
from foveacl.sim.fractal import power_law_field, ring_spectrum
from foveacl.sim.geometry import Encounter
from foveacl.sim.ownship import Turn
from foveacl.sim.panorama import HORIZON_DN
from foveacl.sim.physics import Physics
from foveacl.sim.sensor import Exposure, Sensor
from foveacl.sim.sequence import Camera, Scenario, render
from foveacl.sim.traffic import DARK

SMALL = Camera(160, 120, 0.05)
CLEAN = Sensor(psf_sigma_px=0.0, vignetting=0.0, exposure_drift=0.0, full_well_e=1e9,
               read_noise_e=0.0, jpeg_quality=None)  # fmt: skip


def gt_rows(folder) -> list[list[int]]:
    text = (folder / "gt" / "gt.txt").read_text().split()
    return [[int(v) for v in row.split(",")] for row in text]


def frame(folder, number: int = 1) -> np.ndarray:
    (path,) = (folder / "img").glob(f"{number:06d}.*")
    return cv2.imread(str(path), cv2.IMREAD_GRAYSCALE).astype(float)


def test_contrast_fades_with_range_as_koschmieder(tmp_path):
    """A dark intruder's apparent contrast on a clear sky is its intrinsic contrast times
    exp(-3.912 R / V), measured on the pixels it covers whole (a narrow camera: 0.005 deg/px)."""
    visibility = 10_000.0
    narrow = Camera(96, 96, 0.005)
    for distance in (1000.0, 3000.0, 6000.0):
        folder = tmp_path / f"r{distance:.0f}"
        physics = Physics(visibility_m=visibility, sensor=CLEAN)
        render(Scenario(Encounter("headon", distance), "clear", seed=1, camera=narrow, frames=1,
                        physics=physics), folder)  # fmt: skip
        image = frame(folder)
        ((_, _, x, y, w, h, *_),) = gt_rows(folder)
        box = image[y : y + h, x : x + w]
        row = y + np.unravel_index(box.argmin(), box.shape)[0]
        background = np.median(np.concatenate([image[row, :4], image[row, -4:]]))  # its row's sky
        measured = (box.min() - background) / background
        intrinsic = (DARK * HORIZON_DN - background) / background
        assert measured == pytest.approx(intrinsic * transmission(distance, visibility),
                                         rel=0.05, abs=1.0 / background)  # fmt: skip


def test_cloud_fields_have_a_power_law_spectrum():
    field, gradient = power_law_field(np.random.default_rng(3), (256, 256), 3.0)
    assert (
        field.dtype == np.float32 and abs(field.mean()) < 1e-4 and field.std() == pytest.approx(1)
    )
    assert gradient.std() == pytest.approx(1)
    wavenumbers, power = ring_spectrum(field)
    fitted = (wavenumbers >= 4) & (wavenumbers <= 100)
    slope = np.polyfit(np.log(wavenumbers[fitted]), np.log(power[fitted]), 1)[0]
    assert slope == pytest.approx(-3.0, abs=0.15)
    default, _ = power_law_field(np.random.default_rng(4), (256, 256))  # Lovejoy's clouds
    wavenumbers, power = ring_spectrum(default)
    slope = np.polyfit(np.log(wavenumbers[fitted]), np.log(power[fitted]), 1)[0]
    assert slope == pytest.approx(-3.3, abs=0.15)


def test_the_psf_is_a_gaussian_of_the_configured_sigma():
    sensor = Sensor(psf_sigma_px=0.7, vignetting=0.0, exposure_drift=0.0, full_well_e=1e9,
                    read_noise_e=0.0, jpeg_quality=None)  # fmt: skip
    exposure = Exposure(sensor, (41, 41), 1000.0, 20.0, 1, seed=0)
    radiance = np.full((41, 41), 40.0, np.float32)
    radiance[20, 20] += 200.0  # a point source
    image = exposure.frame(radiance, 0).astype(float) - 40.0
    yy, xx = np.mgrid[:41, :41] - 20
    sigma = np.sqrt((image * (xx**2 + yy**2)).sum() / image.sum() / 2)
    assert sigma == pytest.approx(0.7, abs=0.06)
    assert image.sum() == pytest.approx(200.0, rel=0.05)  # the PSF keeps the light (bar rounding)


def test_noise_is_read_noise_on_black_and_grows_with_signal():
    sensor = Sensor(psf_sigma_px=0.0, vignetting=0.0, exposure_drift=0.0, full_well_e=10_000.0,
                    read_noise_e=80.0, black_level_dn=30.0, jpeg_quality=None)  # fmt: skip
    gain = sensor.electrons_per_dn
    exposure = Exposure(sensor, (300, 300), 1000.0, 20.0, 3, seed=5)
    variances = []
    for k, level in enumerate((0.0, 60.0, 180.0)):
        image = exposure.frame(np.full((300, 300), level, np.float32), k).astype(float)
        assert image.mean() == pytest.approx(level + 30.0, abs=0.1)
        expected = level / gain + (80.0 / gain) ** 2 + 1 / 12  # shot + read + quantisation
        assert image.var() == pytest.approx(expected, rel=0.05)
        variances.append(image.var())
    assert variances[0] < variances[1] < variances[2]


def test_same_seed_same_bytes(tmp_path):
    physics = Physics(turn=Turn(2.0, 10.0), distant_aircraft=True, birds=2)
    scenario = Scenario(Encounter("crossing-left", 4000, 150), "broken", seed=9, camera=SMALL,
                        frames=3, terrain=True, physics=physics)  # fmt: skip
    render(scenario, tmp_path / "a")
    render(scenario, tmp_path / "b")
    for name in ("000001.jpg", "000003.jpg"):
        assert (tmp_path / "a" / "img" / name).read_bytes() == (
            tmp_path / "b" / "img" / name
        ).read_bytes()
    assert (tmp_path / "a" / "meta.json").read_text() == (tmp_path / "b" / "meta.json").read_text()
    render(Scenario(Encounter("crossing-left", 4000, 150), "broken", seed=10, camera=SMALL,
                    frames=1, terrain=True, physics=physics), tmp_path / "c")  # fmt: skip
    assert not np.array_equal(frame(tmp_path / "a"), frame(tmp_path / "c"))


def test_meta_records_the_turn_and_the_scenario(tmp_path):
    physics = Physics(intruder="glider", lit=True, visibility_m=15_000.0, turn=Turn(2.0))
    meta = render(Scenario(Encounter("headon", 5000, 150), "cumulus", seed=2, camera=SMALL,
                           frames=41, physics=physics), tmp_path)  # fmt: skip
    assert meta["visibility_m"] == 15_000.0 and meta["sky"] == "cumulus"
    assert meta["intruder"] == {"kind": "glider", "span": 15.0, "lit": True}
    yaw = np.array([f["attitude"]["yaw"] for f in meta["frames"]])
    assert (yaw[-1] - yaw[0]) / 2.0 == pytest.approx(2.0, abs=0.1)  # 40 frames at 20 fps
    assert all(f["yaw_rate"] == 2.0 for f in meta["frames"])
    first = meta["frames"][0]
    assert first["range"] == pytest.approx(5000) and first["angular_size"] == pytest.approx(
        np.degrees(2 * np.arctan(7.5 / 5000))
    )
    weave = Turn(3.0, 12.0)
    times = np.arange(0, 12, 0.05)
    rate = np.gradient(weave.heading(times), times)
    assert np.allclose(rate[1:-1], weave.yaw_rate(times)[1:-1], atol=0.01)
    assert abs(weave.yaw_rate(times)).max() == pytest.approx(3.0)
    written = json.loads((tmp_path / "meta.json").read_text())
    assert written["physics"]["turn"] == {"rate_deg_s": 2.0, "period_s": None}


def test_distractors_are_not_counted(tmp_path):
    physics = Physics(distant_aircraft=True, birds=3)
    render(Scenario(Encounter("headon", 1500, 150), "clear", seed=4, camera=Camera(320, 240, 0.1),
                    frames=60, physics=physics), tmp_path)  # fmt: skip
    rows = gt_rows(tmp_path)
    intruder = [row for row in rows if row[1] == 1]
    others = [row for row in rows if row[1] != 1]
    assert len(intruder) == 60 and all(row[6:] == [1, 1, 1] for row in intruder)
    assert any(row[7] == 2 for row in others)  # the distant aircraft crosses mid-sequence
    assert all(row[6] == 0 and row[7] == (2 if row[1] == 2 else 3) for row in others)


def test_an_empty_sky_has_no_intruder(tmp_path):
    meta = render(Scenario(Encounter("headon", 3000), "broken", seed=6, camera=SMALL, frames=2,
                           terrain=True, physics=Physics(intruder=None)), tmp_path)  # fmt: skip
    assert meta["intruder"] is None and all(f["range"] is None for f in meta["frames"])
    assert gt_rows(tmp_path) == [] and not any(f["visible"] for f in meta["frames"])


@pytest.mark.parametrize(
    "sky", ["clear", "cumulus", "broken", "stratocumulus", "overcast", "glare"]
)
def test_every_physical_sky_renders(sky, tmp_path):
    render(Scenario(Encounter("converging-below", 2000), sky, seed=3, camera=SMALL, frames=1,
                    terrain=True, physics=Physics(intruder="twin")), tmp_path)  # fmt: skip
    image = frame(tmp_path)
    assert image.shape == (120, 160) and 20 < image.mean() < 250
    assert image[:40].std() > 0.5  # noise at the least


def test_bad_physics():
    with pytest.raises(ValueError, match=r"visibility"):
        Physics(visibility_m=10.0)
    with pytest.raises(ValueError, match=r"intruder one of"):
        Physics(intruder="balloon")
    with pytest.raises(ValueError, match=r"JPEG quality"):
        Sensor(jpeg_quality=0)
    with pytest.raises(ValueError, match=r"turn"):
        Turn(20.0)
    with pytest.raises(ValueError, match=r"sky: expected one of"):
        render(Scenario(Encounter(), "fog", camera=SMALL, frames=1, physics=Physics()),
               "/tmp/never-written")  # fmt: skip
