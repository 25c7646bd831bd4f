"""Tests of the `wristcompass` Python module (run with python3 -m unittest)."""
import os
import subprocess
import tempfile
import unittest

import numpy as np

import wristcompass as wc

SHARED = os.environ.get("WC_SHARED_DIR", os.path.join(os.path.dirname(__file__), "../../../shared"))
HOT3D_ARIA = os.path.join(SHARED, "data/hot3d_sample/Aria/P0003_c701bd11")
# WC_REQUIRE_DATA=1 (CI): missing data, models or tools fail the tests instead of skipping them.
REQUIRE = os.environ.get("WC_REQUIRE_DATA") == "1"


def needs(present, why):
    """Skip unless `present`; under WC_REQUIRE_DATA=1 run anyway (and fail)."""
    return unittest.skipUnless(present or REQUIRE, why)


def rot_x(deg):
    a = np.radians(deg)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def rot_y(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def make_arrays(n=40, videos=("a", "b")):
    """Two videos of n frames; the left hand is missing on every 5th frame."""
    rng = np.random.default_rng(0)
    rows = n * len(videos)
    video = np.repeat(np.array(videos), n)
    frame = np.tile(np.arange(n, dtype=np.int64) * 2, len(videos))
    right = np.tile(np.array([0.2, 0.3, 0.4]), (rows, 21, 1)) + 0.01 * rng.standard_normal((rows, 21, 3))
    left = np.tile(np.array([-0.2, 0.3, 0.4]), (rows, 21, 1)) + 0.01 * rng.standard_normal((rows, 21, 3))
    left[::5] = np.nan
    world_R_cam = np.stack([rot_y(3.0 * i) @ rot_x(1.0 * i) for i in range(rows)])
    world_R_cam[7] = np.nan
    return {
        "video": video,
        "frame": frame,
        "time": frame / 30.0,
        "subject": np.repeat(np.array(["s1", "s2"][: len(videos)]), n),
        "activity": np.repeat(np.array(["cut, stir", "pour"][: len(videos)]), n),
        "right": right,
        "left": left,
        "world_R_cam": world_R_cam,
    }


def geodesic_deg(A, B):
    c = (np.trace(A.T @ B) - 1) / 2
    return np.degrees(np.arccos(np.clip(c, -1, 1)))


class CsvTest(unittest.TestCase):
    def test_round_trip_keeps_values_and_missing_entries(self):
        arrays = make_arrays()
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "data.csv")
            wc.write_csv(path, arrays)
            back = wc.read_csv(path)
        self.assertEqual(back["right"].shape, (80, 21, 3))
        self.assertEqual(list(back["video"][:2]), ["a", "a"])
        self.assertEqual(back["activity"][0], "cut, stir")
        np.testing.assert_array_equal(back["frame"], arrays["frame"])
        np.testing.assert_allclose(back["right"], arrays["right"], atol=1e-9)
        self.assertTrue(np.isnan(back["left"][5]).all())
        self.assertTrue(np.isnan(back["world_R_cam"][7]).all())
        np.testing.assert_allclose(back["world_R_cam"][8], arrays["world_R_cam"][8], atol=1e-9)
        self.assertFalse(back["wrists_only"])

    def test_extra_columns_are_kept(self):
        a = make_arrays()
        n = len(a["frame"])
        a["extras"] = {"note": np.array(["n%d" % i for i in range(n)]), "lab": np.repeat("x", n)}
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "extra.csv")
            wc.write_csv(path, a)
            with open(path) as f:
                self.assertTrue(f.readline().rstrip().endswith(",note,lab"))
            b = wc.read_csv(path)
        self.assertEqual(sorted(b["extras"]), ["lab", "note"])
        np.testing.assert_array_equal(b["extras"]["note"], a["extras"]["note"])

    def test_bad_input_raises_value_error_with_the_place(self):
        arrays = make_arrays()
        arrays["frame"][3] = arrays["frame"][2]
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaisesRegex(ValueError, "increase"):
                wc.write_csv(os.path.join(d, "x.csv"), arrays)
            bad = os.path.join(d, "bad.csv")
            with open(bad, "w") as f:
                f.write("video,frame,time,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z\nv,0,0,1,2,zz,1,2,3\n")
            with self.assertRaisesRegex(ValueError, "bad.csv:2"):
                wc.read_csv(bad)
        del arrays["right"]
        with self.assertRaisesRegex(ValueError, "right"):
            wc.features(arrays)


class FeaturesTest(unittest.TestCase):
    def test_4d_is_distance_and_direction_of_left_minus_right(self):
        arrays = make_arrays()
        f = wc.features(arrays, "4d")
        self.assertEqual(f.shape, (80, 4))
        d = arrays["left"][:, 0] - arrays["right"][:, 0]
        norm = np.linalg.norm(d, axis=1)
        ok = ~np.isnan(norm)
        np.testing.assert_allclose(f[ok, 0], norm[ok], rtol=1e-12)
        np.testing.assert_allclose(f[ok, 1:], d[ok] / norm[ok, None], rtol=1e-12)
        self.assertTrue(np.isnan(f[::5]).all())
        f126 = wc.features(arrays, "126d")
        np.testing.assert_allclose(f126[1, :63], arrays["right"][1].ravel())
        np.testing.assert_allclose(f126[1, 63:], arrays["left"][1].ravel())
        with self.assertRaisesRegex(ValueError, "kind"):
            wc.features(arrays, "5d")


class EvaluateTest(unittest.TestCase):
    def test_one_rotation_per_video_is_aligned_away(self):
        truth = make_arrays()
        pred = dict(truth)
        G = rot_y(40) @ rot_x(-25)
        pred["world_R_cam"] = np.einsum("ij,njk->nik", G, truth["world_R_cam"])
        report = wc.evaluate(truth, pred)
        self.assertLess(report["median_deg"], 1e-6)
        self.assertEqual(report["videos"], 2)
        # A per-frame perturbation is not: 5 degrees about x on every frame
        # alternately +/- leaves a 5 degree error after alignment.
        signs = np.where(np.arange(80) % 2 == 0, 5.0, -5.0)
        noisy = dict(truth)
        noisy["world_R_cam"] = np.stack([R @ rot_x(s) for R, s in zip(truth["world_R_cam"], signs)])
        self.assertGreater(wc.evaluate(truth, noisy)["median_deg"], 3.0)


class PredictTest(unittest.TestCase):
    @needs(os.environ.get("WC_CLI"), "WC_CLI (the wristcompass binary) not set")
    def test_causal_prediction_does_not_look_ahead(self):
        cli = os.environ["WC_CLI"]
        with tempfile.TemporaryDirectory() as d:
            data, model = os.path.join(d, "sim.csv"), os.path.join(d, "gru.wcm")
            subprocess.run([cli, "simulate", "--preset", "taco", "--seed", "3", "--subjects", "2",
                            "--videos", "2", "-o", data], check=True, capture_output=True)
            subprocess.run([cli, "train", data, "-o", model, "--epochs", "1"], check=True,
                           capture_output=True)
            arrays = wc.read_csv(data)
            first = arrays["video"] == arrays["video"][0]
            one = {k: v[first] if isinstance(v, np.ndarray) else v for k, v in arrays.items()}
            head = {k: v[:40] if isinstance(v, np.ndarray) else v for k, v in one.items()}
            full_causal = wc.predict(model, one, causal=True)
            head_causal = wc.predict(model, head, causal=True)
            full_offline = wc.predict(model, one)
            head_offline = wc.predict(model, head)
            online = wc.OnlinePredictor(model)
        ok = ~np.isnan(head_causal[:, 0, 0])
        self.assertGreater(ok.sum(), 30)
        np.testing.assert_allclose(full_causal[:40][ok], head_causal[ok], atol=1e-5)
        self.assertGreater(np.abs(full_offline[:40][ok] - head_offline[ok]).max(), 1e-4)
        # The streaming predictor gives the same rotations, frame by frame.
        for i in range(40):
            r = online.push(head["right"][i], head["left"][i])
            if ok[i]:
                np.testing.assert_allclose(r, head_causal[i], atol=1e-4)
            else:
                self.assertIsNone(r)
        with self.assertRaisesRegex(ValueError, "expected None"):
            online.push(np.zeros((2, 2)), None)

    def test_bad_model_file_raises(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "model.wcm")
            with open(path, "wb") as f:
                f.write(b"not a model")
            with self.assertRaisesRegex(ValueError, "model.wcm"):
                wc.predict(path, make_arrays())

    @needs(os.environ.get("WC_CLI"), "WC_CLI (the wristcompass binary) not set")
    def test_constant_model_predicts_one_rotation_on_valid_frames(self):
        arrays = make_arrays()
        with tempfile.TemporaryDirectory() as d:
            data = os.path.join(d, "train.csv")
            model = os.path.join(d, "constant.wcm")
            wc.write_csv(data, arrays)
            subprocess.run([os.environ["WC_CLI"], "train", data, "-o", model, "--arch", "constant"],
                           check=True, capture_output=True)
            pred = wc.predict(model, arrays)
        self.assertEqual(pred.shape, (80, 3, 3))
        valid = ~np.isnan(arrays["left"][:, 0, 0])
        self.assertTrue(np.isnan(pred[~valid]).all())
        first = pred[valid][0]
        np.testing.assert_allclose(first.T @ first, np.eye(3), atol=1e-6)
        for R in pred[valid]:
            self.assertLess(geodesic_deg(R, first), 1e-6)


class ModelApiTest(unittest.TestCase):
    """simulate -> train -> Model.predict -> evaluate, all in Python, as the CLI does it."""

    @classmethod
    def setUpClass(cls):
        cls.train_data = wc.simulate("taco", seed=3, subjects=4, min_seconds=2, max_seconds=2)
        cls.test_data = wc.simulate("taco", seed=4, subjects=2, videos=3, min_seconds=2,
                                    max_seconds=2)
        cls.model, cls.summary = wc.train(cls.train_data, epochs=2, seed=1, ensemble=2,
                                          threads=1)

    def test_simulate_gives_ground_truth(self):
        d = self.test_data
        self.assertEqual(len(set(d["video"])), 3)
        R = d["world_R_cam"]
        self.assertTrue(np.isfinite(R).all())
        self.assertLess(np.abs(R[0] @ R[0].T - np.eye(3)).max(), 1e-9)

    def test_train_reports_the_learning_curve(self):
        s = self.summary
        self.assertEqual(s["epochs_run"], 2)
        self.assertEqual(len(s["epochs"]), 2)
        self.assertEqual(s["epochs"][s["best_epoch"] - 1]["val_deg"], s["best_val_deg"])
        self.assertEqual(s["label"], "gru 4d W=12")
        self.assertGreater(s["train_windows"], s["val_windows"])
        self.assertEqual(self.model.ensemble_size, 2)
        self.assertEqual(self.model.config["arch"], "gru")
        self.assertEqual(self.model.config["window"], 12)

    def test_predict_many_with_spread_save_and_reload(self):
        R, spread = self.model.predict(self.test_data)
        n = len(self.test_data["frame"])
        self.assertEqual(R.shape, (n, 3, 3))
        self.assertEqual(spread.shape, (n,))
        ok = np.isfinite(R).all(axis=(1, 2))
        self.assertGreater(ok.mean(), 0.5)
        np.testing.assert_array_equal(np.isfinite(spread), ok)
        self.assertLess(np.abs(R[ok][0] @ R[ok][0].T - np.eye(3)).max(), 1e-6)
        R2, _ = self.model.predict(self.test_data)
        np.testing.assert_array_equal(R, R2)
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "m.wcm")
            self.model.save(path)
            loaded = wc.Model(path)
            self.assertEqual(loaded.path, path)
            np.testing.assert_array_equal(loaded.predict(self.test_data)[0], R)
            np.testing.assert_array_equal(wc.predict(path, self.test_data), R)

    @needs(os.environ.get("WC_CLI"), "WC_CLI (the wristcompass binary) not set")
    def test_evaluate_is_the_dict_of_eval_json(self):
        R, _ = self.model.predict(self.test_data)
        pred = dict(self.test_data, world_R_cam=R)
        report = wc.evaluate(self.test_data, pred)
        with tempfile.TemporaryDirectory() as d:
            truth_csv, pred_csv, out = (os.path.join(d, n) for n in ("t.csv", "p.csv", "e.json"))
            wc.write_csv(truth_csv, self.test_data)
            wc.write_csv(pred_csv, pred)
            subprocess.run([os.environ["WC_CLI"], "eval", truth_csv, pred_csv, "--json", out],
                           check=True, capture_output=True)
            import json
            with open(out) as f:
                cli = json.load(f)
        self.assertEqual(sorted(report), sorted(cli))
        self.assertAlmostEqual(report["median_deg"], cli["median_deg"], places=6)

    def test_default_model_and_bad_parameters(self):
        default = wc.Model()
        self.assertEqual(default.path, wc.default_model_path())
        self.assertEqual(default.config["features"], "4d")
        _, spread = default.predict(self.test_data)
        self.assertEqual(spread is None, default.ensemble_size == 1)
        with self.assertRaisesRegex(ValueError, "`max_epochs` must be at least 1, got 0"):
            wc.train(self.train_data, epochs=0)
        with self.assertRaisesRegex(ValueError, "arch: expected gru"):
            wc.train(self.train_data, arch="transformer")
        with self.assertRaisesRegex(ValueError, "`subjects` must be positive"):
            wc.simulate(subjects=0)
        with self.assertRaisesRegex(ValueError, "preset: unknown"):
            wc.simulate("nosuch")
        with self.assertRaisesRegex(ValueError, "no such file|cannot open"):
            wc.Model("/nonexistent.wcm")


class FormatsTest(unittest.TestCase):
    def test_tum_round_trip(self):
        arrays = make_arrays(videos=("a",))
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "a.txt")
            wc.write_format("tum", path, arrays)
            back = wc.read_format("tum", [path])
        keep = ~np.isnan(arrays["world_R_cam"][:, 0, 0])
        np.testing.assert_allclose(back["world_R_cam"], arrays["world_R_cam"][keep], atol=1e-9)
        np.testing.assert_array_equal(back["frame"], arrays["frame"][keep])

    def test_hot3d_aria_sample(self):
        if not os.path.isdir(HOT3D_ARIA) and not REQUIRE:
            self.skipTest("HOT3D sample absent: " + HOT3D_ARIA)
        a = wc.read_format("hot3d", [HOT3D_ARIA])
        self.assertEqual(len(a["frame"]), 34)
        z = np.concatenate([a["left"][:, 0, 2], a["right"][:, 0, 2]])
        self.assertTrue(((z > 0.1) & (z < 0.6)).all())
        dist = np.linalg.norm(a["left"][:, 0] - a["right"][:, 0], axis=1)
        self.assertTrue(((dist > 0.3) & (dist < 0.5)).all())


if __name__ == "__main__":
    unittest.main()


CACHE = wc.cache_dir()
PHOTO = os.path.join(CACHE, "images/2009_004587.jpg")
MODELS = os.path.join(CACHE, "models/hand_landmark_full.tflite")


@needs(os.path.exists(PHOTO) and os.path.exists(MODELS),
                     "photo or models missing: run scripts/fetch_test_images, fetch_models")
class VisionTest(unittest.TestCase):
    # 2009_004587.jpg: the man's right hand on his hip, wrist at about
    # (34, 441) px, his left hand raised at about (282, 228) (read by eye; see
    # src/vision/pipeline_test.cc).
    def test_tracker_finds_and_lifts_both_hands_of_a_real_photo(self):
        image = wc.read_image(PHOTO)
        self.assertEqual(image.shape, (500, 400, 3))
        self.assertEqual(image.dtype, np.uint8)
        hands = wc.HandTracker(tracking=False).process(image, fov=60)
        self.assertEqual(len(hands), 2)
        by_side = {h["side"]: h for h in hands}
        self.assertLess(np.linalg.norm(by_side["right"]["image"][0] - [34, 441]), 45)
        self.assertLess(np.linalg.norm(by_side["left"]["image"][0] - [282, 228]), 28)
        self.assertGreater(by_side["right"]["right_score"], 0.8)
        for h in hands:
            self.assertEqual(h["camera"].shape, (21, 3))
            self.assertTrue(np.all(h["camera"][:, 2] > 0.1))
            palm = np.linalg.norm(h["camera"][9] - h["camera"][0])
            self.assertTrue(0.06 < palm < 0.13, palm)

    def test_the_int8_hand_model_finds_the_same_hands(self):
        image = wc.read_image(PHOTO)
        full = {h["side"]: h for h in
                wc.HandTracker(hand_model="full", tracking=False).process(image, fov=60)}
        int8 = {h["side"]: h for h in
                wc.HandTracker(hand_model="int8", tracking=False).process(image, fov=60)}
        self.assertEqual(sorted(int8), ["left", "right"])
        for side in ("left", "right"):
            apart = np.linalg.norm(int8[side]["image"][0] - full[side]["image"][0])
            self.assertLess(apart, 15, side)  # pixels, on hands 55-90 px long

    def test_extract_an_image_folder_skips_a_bad_frame(self):
        with tempfile.TemporaryDirectory() as d:
            with open(PHOTO, "rb") as f:
                data = f.read()
            for i in range(3):
                with open(os.path.join(d, "f%d.jpg" % i), "wb") as f:
                    f.write(data)
            with open(os.path.join(d, "f1b.jpg"), "w") as f:
                f.write("not a jpeg")
            arrays, stats = wc.extract(d, fov=60)
        self.assertEqual(stats["frames"], 3)
        self.assertEqual(stats["skipped"], 1)
        self.assertEqual(stats["with_both"], 3)
        self.assertEqual(arrays["right"].shape, (3, 21, 3))
        self.assertTrue(np.all(np.isfinite(arrays["right"])) and np.all(np.isfinite(arrays["left"])))
        # The same hands as one frame through the tracker.
        hands = wc.HandTracker(tracking=False).process(wc.read_image(PHOTO), fov=60)
        right = [h for h in hands if h["side"] == "right"][0]
        self.assertLess(np.linalg.norm(arrays["right"][0, 0] - right["camera"][0]), 0.05)

    def test_extract_rescales_a_camera_file_to_the_frames(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "P01_01.json")
            with open(path, "w") as f:
                f.write('{"camera": {"id": 1, "model": "OPENCV", "width": 200, "height": 250,'
                        ' "params": [173.2, 173.2, 100, 125, 0, 0, 0, 0]}, "images": {}}')
            _, stats = wc.extract(PHOTO, camera=path)
        np.testing.assert_allclose(stats["intrinsics"], (346.4, 346.4, 199.5, 249.5))

    def test_bad_input_raises_value_error(self):
        with self.assertRaisesRegex(ValueError, "no such file"):
            wc.extract("/nonexistent/video.mp4")
        with self.assertRaisesRegex(ValueError, "full, lite or int8"):
            wc.HandTracker(hand_model="huge")
        with self.assertRaisesRegex(ValueError, "uint8 BGR"):
            wc.HandTracker().process(np.zeros((10, 10), np.uint8))
        with self.assertRaisesRegex(ValueError, "fisheye takes 4 values"):
            wc.HandTracker().process(np.zeros((10, 10, 3), np.uint8), distortion="fisheye:1")
        with self.assertRaisesRegex(ValueError, "`palm_every` needs tracking"):
            wc.HandTracker(tracking=False, palm_every=3)
        with self.assertRaisesRegex(ValueError, r"`palm_every` must be in \[1, 1000\]"):
            wc.extract(PHOTO, palm_every=0)


CLIP = os.path.join(SHARED, "data/hot3d_clips/clip-001907.mp4")
ARIA_CALIBRATION = os.path.join(HOT3D_ARIA, "mps/slam/online_calibration.jsonl")
LABELS = os.path.join(os.path.dirname(__file__), "../../src/pipeline/testdata/clip-001907_colmap.csv")


@needs(os.path.exists(CLIP) and os.path.exists(ARIA_CALIBRATION),
                     "real Aria clip or calibration missing (../shared/data)")
class MotionTest(unittest.TestCase):
    def test_visual_track_and_fusion_of_a_real_clip(self):
        track = wc.visual(CLIP, camera=ARIA_CALIBRATION, mask_top=16, mask_bottom=10,
                          mask_hands=False)
        self.assertEqual(track["video"], "clip-001907")
        self.assertEqual(track["prev_R_cam"].shape, (150, 3, 3))
        self.assertGreaterEqual(int(track["valid"].sum()), 145)
        truth = wc.read_csv(LABELS)
        n = len(track["frame"])
        pred = {"video": np.array([track["video"]] * n), "frame": track["frame"],
                "time": track["time"], "right": np.full((n, 21, 3), np.nan),
                "left": np.full((n, 21, 3), np.nan), "wrists_only": True}
        pred["world_R_cam"] = wc.fuse(track)                     # vision alone
        alone = wc.evaluate(truth, pred)
        self.assertEqual(alone["coverage"], 1.0)
        self.assertLess(alone["median_deg"], 2.0)
        self.assertLess(alone["median_deg"], 0.3 * alone["constant_median_deg"])
        # The labels themselves as the hands' measurement pull it closer still.
        hands = dict(truth)
        fused = wc.fuse(track, hands, hand_sigma=2.0)
        pred["world_R_cam"] = fused
        self.assertLess(wc.evaluate(truth, pred)["median_deg"], alone["median_deg"])
        causal = wc.fuse(track, hands, causal=True)
        self.assertEqual(causal.shape, (150, 3, 3))
        bad = dict(track)
        bad["confidence"] = track["confidence"] + 2
        with self.assertRaisesRegex(ValueError, "confidence of frame 0 is not in"):
            wc.fuse(bad)
        with self.assertRaisesRegex(ValueError, "solver: expected"):
            wc.visual(CLIP, solver="magic")
        with self.assertRaisesRegex(ValueError, "hidden background 'fog:1-2'"):
            wc.visual(CLIP, hide_background="fog:1-2")
        with self.assertRaisesRegex(ValueError, "needs the tracked hands"):
            wc.visual(CLIP, mask_hands=False, hide_background="blank:1-2")
        with self.assertRaisesRegex(ValueError, "sfm_step must be >= 0"):
            wc.visual(CLIP, sfm_step=-1)
        with self.assertRaisesRegex(ValueError, "anchor: sigma must be in"):
            wc.visual(CLIP, sfm_step=3, sfm_sigma=0)
        with self.assertRaisesRegex(ValueError, "sfm_features: unknown features 'orb'"):
            wc.visual(CLIP, sfm_step=3, sfm_features="orb")

    def test_run_a_real_clip_in_every_mode(self):
        truth = wc.read_csv(LABELS)
        out = wc.run(CLIP, camera=ARIA_CALIBRATION, mask_top=16, mask_bottom=10)
        self.assertEqual(out["video"], "clip-001907")
        self.assertEqual(out["world_R_cam"].shape, (150, 3, 3))
        self.assertFalse(np.isnan(out["world_R_cam"]).any())      # fused: every frame
        self.assertEqual(out["stats"]["with_rotation"], 150)
        self.assertEqual(out["hands"]["right"].shape, (150, 21, 3))
        self.assertEqual(len(out["visual"]["frame"]), 150)
        pred = dict(out["hands"])
        pred["world_R_cam"] = out["world_R_cam"]
        fused = wc.evaluate(truth, pred)
        self.assertEqual(fused["coverage"], 1.0)
        self.assertLess(fused["median_deg"], 0.3 * fused["constant_median_deg"])
        # The hand model alone: NaN where it has no rotation, no visual track.
        alone = wc.run(CLIP, mode="hands-only", camera=ARIA_CALIBRATION, causal=True)
        self.assertIsNone(alone["visual"])
        predicted = ~np.isnan(alone["world_R_cam"][:, 0, 0])
        self.assertEqual(int(predicted.sum()), alone["stats"]["with_rotation"])
        self.assertLessEqual(int(predicted.sum()), alone["stats"]["with_both"])
        vision = wc.run(CLIP, mode="vision-only", camera=ARIA_CALIBRATION, mask_top=16,
                        mask_bottom=10)
        self.assertNotIn("hand_used", vision["stats"])
        with self.assertRaisesRegex(ValueError, "mode: expected fused"):
            wc.run(CLIP, mode="eyes")
        with self.assertRaisesRegex(ValueError, "anchoring needs the whole video"):
            wc.run(CLIP, causal=True, sfm_step=3)
        with self.assertRaisesRegex(ValueError, "model does not apply"):
            wc.run(CLIP, mode="vision-only", model="x.wcm")
        with self.assertRaisesRegex(ValueError, "sfm_features needs sfm_step"):
            wc.run(CLIP, sfm_features="opencv")
        # The keyframe odometry in place of the two-view chain, vision alone.
        odometry = wc.run(CLIP, mode="vision-only", camera=ARIA_CALIBRATION, mask_top=16,
                          mask_bottom=10, tracker="odometry")
        self.assertGreaterEqual(odometry["visual"]["keyframes"], 2)
        self.assertGreaterEqual(odometry["visual"]["maps"], 1)
        self.assertGreater(odometry["visual"]["landmarks"], 100)
        pred = dict(out["hands"])
        pred["world_R_cam"] = odometry["world_R_cam"]
        seen = wc.evaluate(truth, pred)
        self.assertLess(seen["median_deg"], 0.3 * seen["constant_median_deg"])
        with self.assertRaisesRegex(ValueError, "solver applies with tracker"):
            wc.run(CLIP, tracker="odometry", solver="rotation")
        with self.assertRaisesRegex(ValueError, "tracker: expected two-view or odometry"):
            wc.run(CLIP, tracker="orb")
