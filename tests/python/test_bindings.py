"""The Python module against the library it wraps: fits from numpy arrays agree with
fits from files and recover a rendered material; bad input raises the right
exception with the CLI's line; float32 arrays are read in place; the GIL is
released while a fit runs."""

import json
import os
import tempfile
import threading
import time
import unittest

import numpy as np

import ctfit
from ctfit import _ctfit

LIGHT = [-0.4, 0.3, 1.0]
CIRCLE = (64.0, 64.0, 52.0)
TRUTH = {"m": 0.25, "eta": 1.6, "ks": 0.45, "kd": [0.5, 0.35, 0.2], "ambient": [0.0, 0.0, 0.0]}


def truth_material():
    return {"schema": "ctfit.material/1", "parameters": dict(TRUTH)}


class Fixture(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="ctfit_python_")
        cls.image = ctfit.render(truth_material(), LIGHT, size=128, circle=CIRCLE)


class RoundTrip(Fixture):
    def test_render_gives_a_float32_picture_of_the_sphere(self):
        self.assertEqual(self.image.shape, (128, 128, 3))
        self.assertEqual(self.image.dtype, np.float32)
        self.assertGreater(self.image[64, 64].max(), 0.1)
        self.assertEqual(self.image[2, 2].max(), 0.0)

    def test_fit_of_an_array_recovers_the_rendered_material(self):
        got = ctfit.fit(self.image, lights=LIGHT, circle=CIRCLE, light_sigma=0)
        self.assertEqual(got["schema"], "ctfit.material/1")
        p = got["parameters"]
        for k in ("m", "eta", "ks"):
            self.assertAlmostEqual(p[k], TRUTH[k], delta=0.01 * TRUTH[k], msg=k)
        for c in range(3):
            self.assertAlmostEqual(p["kd"][c], TRUTH["kd"][c], delta=2e-3)

    def test_a_reference_ball_makes_the_material_absolute(self):
        # The rendered sphere beside a matte ball of albedo 0.5, both under a light
        # of intensity 2: with reference= the fit divides the light out again.
        grey = {"schema": "ctfit.material/1",
                "parameters": {"m": 0.3, "eta": 1.5, "ks": 0.0, "kd": [2 * 0.5 / np.pi] * 3}}
        both = np.concatenate([2 * self.image,
                               ctfit.render(grey, LIGHT, size=128, circle=CIRCLE)], axis=1)
        got = ctfit.fit(np.ascontiguousarray(both), lights=LIGHT, circle=CIRCLE,
                        reference="192,64,52=0.5", pixel_footprint="area")
        self.assertAlmostEqual(got["reference"]["light_intensity"][1], 2.0, delta=2e-3)
        for c in range(3):
            self.assertAlmostEqual(got["parameters"]["kd"][c], TRUTH["kd"][c], delta=2e-3)

    def test_array_and_file_give_the_same_fit(self):
        import OpenImageIO as oiio

        path = os.path.join(self.dir, "sphere.exr")
        out = oiio.ImageOutput.create(path)
        out.open(path, oiio.ImageSpec(128, 128, 3, "float"))
        out.write_image(self.image)
        out.close()
        from_file = ctfit.fit(path, lights=LIGHT, circle=CIRCLE, threads=1)
        from_array = ctfit.fit(self.image, lights=LIGHT, circle=CIRCLE, threads=1)
        for k in ("m", "eta", "ks"):
            self.assertAlmostEqual(from_file["parameters"][k], from_array["parameters"][k], delta=1e-12)
        self.assertEqual(from_file["parameters"]["kd"], from_array["parameters"]["kd"])

    def test_uint8_srgb_array_fits_like_its_linear_values(self):
        srgb = np.where(self.image <= 0.0031308, 12.92 * self.image,
                        1.055 * np.power(np.clip(self.image, 0, 1), 1 / 2.4) - 0.055)
        eight = np.round(np.clip(srgb, 0, 1) * 255).astype(np.uint8)
        got = ctfit.fit(eight, lights=LIGHT, circle=CIRCLE)
        self.assertAlmostEqual(got["parameters"]["m"], TRUTH["m"], delta=0.02)

    def test_material_files_round_trip_and_render_back(self):
        got = ctfit.fit(self.image, lights=LIGHT, circle=CIRCLE)
        path = os.path.join(self.dir, "material.json")
        ctfit.write_material(got, path)
        self.assertEqual(ctfit.read_material(path), got)
        again = ctfit.render(path, LIGHT, size=128, circle=CIRCLE)
        self.assertLess(np.abs(again - self.image).max(), 0.02)

    def test_detect_finds_the_rendered_circle(self):
        found = ctfit.detect(self.image)
        self.assertGreaterEqual(len(found), 1)
        cx, cy, r = found[0]["circle"]
        self.assertAlmostEqual(cx, CIRCLE[0], delta=0.5)
        self.assertAlmostEqual(cy, CIRCLE[1], delta=0.5)
        self.assertAlmostEqual(r, CIRCLE[2], delta=0.5)


class Errors(Fixture):
    def test_bad_usage_is_a_value_error_with_the_clis_line(self):
        with self.assertRaisesRegex(ValueError, "^--fix bogus=1: unknown parameter 'bogus'"):
            ctfit.fit(self.image, lights=LIGHT, circle=CIRCLE, fix={"bogus": 1})
        with self.assertRaisesRegex(ValueError, "expected 1, 3 or 4 channels, got 2"):
            ctfit.fit(np.zeros((8, 8, 2), np.float32), lights=LIGHT)
        with self.assertRaisesRegex(ValueError, "float64"):
            ctfit.fit(np.zeros((8, 8, 3)), lights=LIGHT)
        with self.assertRaisesRegex(ValueError, "unknown key 'modle'"):
            ctfit.fit(self.image, lights=LIGHT, modle="auto")
        with self.assertRaisesRegex(ValueError, "lights: required"):
            ctfit.fit(self.image)

    def test_a_missing_file_is_an_os_error_naming_it(self):
        missing = os.path.join(self.dir, "missing.png")
        with self.assertRaisesRegex(OSError, "missing.png"):
            ctfit.fit(missing, lights=LIGHT)
        with self.assertRaises(OSError):
            ctfit.read_material(missing)

    def test_no_usable_fit_is_a_fit_error(self):
        with self.assertRaisesRegex(ctfit.FitError, "images\\[0\\]: "):
            ctfit.fit(np.zeros((64, 64, 3), np.float32), lights=LIGHT, circle=(32, 32, 20))
        with self.assertRaisesRegex(ctfit.FitError, "no sphere found"):
            ctfit.fit(np.full((64, 64, 3), 0.3, np.float32), lights=LIGHT)

    def test_an_invalid_material_is_refused_before_writing(self):
        path = os.path.join(self.dir, "bad.json")
        with self.assertRaises(OSError):
            ctfit.write_material({"parameters": {"m": -1}}, path)
        self.assertFalse(os.path.exists(path))


class NoCopy(Fixture):
    def test_a_contiguous_float32_array_is_read_in_place(self):
        image = np.ascontiguousarray(self.image)
        [address] = _ctfit.pixel_addresses("{}", [image])
        self.assertEqual(address, image.ctypes.data)

    def test_other_layouts_are_copied(self):
        strided = self.image[:, ::-1, :]
        [address] = _ctfit.pixel_addresses("{}", [strided])
        self.assertNotEqual(address, strided.ctypes.data)
        eight = (self.image * 255).astype(np.uint8)
        [address] = _ctfit.pixel_addresses("{}", [eight])
        self.assertNotEqual(address, eight.ctypes.data)
        # sRGB-encoded float values need decoding: a copy.
        [address] = _ctfit.pixel_addresses(json.dumps({"colorspace": "srgb"}), [self.image])
        self.assertNotEqual(address, self.image.ctypes.data)

    def test_the_array_outlives_its_use_and_is_left_unchanged(self):
        image = self.image.copy()
        ctfit.fit(image, lights=LIGHT, circle=CIRCLE)
        np.testing.assert_array_equal(image, self.image)


class Gil(Fixture):
    def fit_once(self):
        ctfit.fit(self.big, lights=LIGHT, circle=(128, 128, 104), threads=1)

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        # With a little noise this capture converges in a few iterations (about 1 s).
        clean = ctfit.render(truth_material(), LIGHT, size=256, circle=(128, 128, 104))
        noise = np.random.default_rng(1).normal(0.0, 0.005, clean.shape)
        cls.big = (clean + noise).astype(np.float32)

    def test_python_runs_while_a_fit_does(self):
        worker = threading.Thread(target=self.fit_once)
        ticks = 0
        worker.start()
        while worker.is_alive():
            ticks += 1
            time.sleep(0.001)
        worker.join()
        # Held, the GIL would let this loop run only before and after the fit.
        self.assertGreater(ticks, 20)

    def test_two_threads_fit_at_once(self):
        # With the GIL held the second fit could only run after the first, so
        # they would end a whole fit apart; released, they run side by side
        # (on two cores, or time-sliced on one under load) and end together,
        # however loaded the machine.
        self.fit_once()  # warm
        start = time.perf_counter()
        self.fit_once()
        one = time.perf_counter() - start
        ends = []

        def timed():
            self.fit_once()
            ends.append(time.perf_counter())

        threads = [threading.Thread(target=timed) for _ in range(2)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        two = time.perf_counter() - start
        gap = abs(ends[0] - ends[1])
        print(f"\none fit {one:.3f} s, two at once {two:.3f} s (ratio {two / one:.2f}), "
              f"their ends {gap:.3f} s apart")
        self.assertLess(gap, 0.5 * (two - gap))

if __name__ == "__main__":
    unittest.main()
