#!/usr/bin/env python3
"""Golden numbers for vidloc's lens models (crates/vidloc-data/src/lens), from OpenCV.

Writes undistort_golden.json next to this script; crates/vidloc-data/tests/lens.rs compares the
Rust implementation against it. Run with

    python3 -m pip install opencv-python-headless numpy
    python3 crates/vidloc-data/tests/golden/undistort_golden.py

Points are normalized image coordinates (camera matrix = identity), so OpenCV's pixel functions
give the normalized results directly:

* distort:      cv2.projectPoints of (x, y, 1) with rvec = tvec = 0; cv2.fisheye.distortPoints;
* undistort:    cv2.undistortPoints with criteria COUNT 200 (converged) and with the default
                criteria (exactly 5 iterations); cv2.fisheye.undistortPoints with COUNT + EPS (50, 1e-14)
                and with its default criteria;
* images:       cv2.undistort(img, K, D) (newCameraMatrix = K, INTER_LINEAR, black border) and
                cv2.fisheye.undistortImage(img, K, D, Knew=K) on a smooth 32x24 RGB image; the
                float map of cv2.initUndistortRectifyMap at a few pixels; a 16-bit depth image
                through cv2.remap(INTER_NEAREST) with that float map.
"""

import json
import os

import cv2
import numpy as np

# OpenCV's distCoeffs order: k1 k2 p1 p2 k3 k4 k5 k6.
MODELS = {
    "SIMPLE_RADIAL": {"params": {"k": -0.2}, "opencv": [-0.2, 0, 0, 0]},
    "RADIAL": {"params": {"k1": -0.25, "k2": 0.08}, "opencv": [-0.25, 0.08, 0, 0]},
    "OPENCV": {
        "params": {"k1": -0.28, "k2": 0.07, "p1": 0.0012, "p2": -0.0009},
        "opencv": [-0.28, 0.07, 0.0012, -0.0009],
    },
    "FULL_OPENCV": {
        "params": {"k1": -0.3, "k2": 0.1, "p1": 0.001, "p2": -0.002, "k3": -0.02, "k4": 0.05, "k5": 0.01, "k6": 0.002},
        "opencv": [-0.3, 0.1, 0.001, -0.002, -0.02, 0.05, 0.01, 0.002],
    },
    "OPENCV_FISHEYE": {
        "params": {"k1": 0.05, "k2": -0.01, "k3": 0.003, "k4": -0.0005},
        "fisheye": [0.05, -0.01, 0.003, -0.0005],
    },
}

# Normalized points covering a 4:3 image with a focal length of about its width (corners included).
POINTS = [[x, y] for y in (-0.42, -0.2, 0.0, 0.15, 0.42) for x in (-0.55, -0.3, 0.0, 0.1, 0.55)]

IDENTITY = np.eye(3)


def count(n):
    return (cv2.TERM_CRITERIA_COUNT, n, 0.0)


def points_case(model):
    pts = np.array(POINTS, dtype=np.float64)
    out = {"points": POINTS}
    if "fisheye" in model:
        d = np.array(model["fisheye"], dtype=np.float64)
        distorted = cv2.fisheye.distortPoints(pts.reshape(-1, 1, 2), IDENTITY, d).reshape(-1, 2)
        out["distorted"] = distorted.tolist()
        # COUNT alone would divide 0 by 0 at the centre; EPS stops there (and once converged).
        criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 50, 1e-14)
        und = cv2.fisheye.undistortPoints(pts.reshape(-1, 1, 2), IDENTITY, d, criteria=criteria)
        assert np.all(np.abs(und) < 10), "fisheye undistortPoints did not converge"
        out["undistorted"] = und.reshape(-1, 2).tolist()
        und = cv2.fisheye.undistortPoints(pts.reshape(-1, 1, 2), IDENTITY, d)
        out["undistorted_default"] = und.reshape(-1, 2).tolist()
    else:
        d = np.array(model["opencv"], dtype=np.float64)
        xyz = np.hstack([pts, np.ones((len(pts), 1))])
        distorted, _ = cv2.projectPoints(xyz, np.zeros(3), np.zeros(3), IDENTITY, d)
        out["distorted"] = distorted.reshape(-1, 2).tolist()
        und = cv2.undistortPoints(pts.reshape(-1, 1, 2), IDENTITY, d, criteria=count(200))
        out["undistorted"] = und.reshape(-1, 2).tolist()
        und = cv2.undistortPoints(pts.reshape(-1, 1, 2), IDENTITY, d)
        out["undistorted_5_iterations"] = und.reshape(-1, 2).tolist()
    return out


W, H = 32, 24
K = {"fx": 30.0, "fy": 29.0, "cx": 15.3, "cy": 11.6}
KM = np.array([[K["fx"], 0, K["cx"]], [0, K["fy"], K["cy"]], [0, 0, 1]], dtype=np.float64)


def source_image():
    """Smooth (at most 9 grey levels per pixel), so map quantization stays under one level."""
    y, x = np.mgrid[0:H, 0:W]
    r = 7 * x + 10
    g = 9 * y + 20
    b = 128 + np.round(60 * np.sin(x / 5.0) * np.cos(y / 4.0))
    return np.dstack([r, g, b]).astype(np.uint8)


def depth_image():
    y, x = np.mgrid[0:H, 0:W]
    return (1000 + 37 * x + 101 * y).astype(np.uint16)


def image_case(name, undistort, map_fn):
    img = source_image()
    out = undistort(img)
    m1, m2 = map_fn(cv2.CV_32FC1)
    depth = depth_image()
    remapped_depth = cv2.remap(depth, m1, m2, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    samples = [[0, 0], [W - 1, 0], [5, 7], [16, 12], [W - 1, H - 1]]
    return {
        "model": name,
        "undistorted_rgb": out.reshape(-1).tolist(),
        "map": [[u, v, float(m1[v, u]), float(m2[v, u])] for u, v in samples],
        "undistorted_depth": remapped_depth.reshape(-1).tolist(),
    }


def main():
    golden = {"models": {}, "image": {"width": W, "height": H, "intrinsics": K}}
    for name, model in MODELS.items():
        case = points_case(model)
        case["params"] = model["params"]
        golden["models"][name] = case
    golden["image"]["source_rgb"] = source_image().reshape(-1).tolist()
    golden["image"]["source_depth"] = depth_image().reshape(-1).tolist()
    # Pincushion, so that the undistorted corners have no source pixels (black).
    d = np.array([0.2, 0.05, 0.002, -0.001], dtype=np.float64)
    opencv = image_case(
        "OPENCV",
        lambda img: cv2.undistort(img, KM, d),
        lambda t: cv2.initUndistortRectifyMap(KM, d, None, KM, (W, H), t),
    )
    opencv["params"] = {"k1": 0.2, "k2": 0.05, "p1": 0.002, "p2": -0.001}
    fd = np.array([0.08, -0.02, 0.004, -0.001], dtype=np.float64)
    fisheye = image_case(
        "OPENCV_FISHEYE",
        lambda img: cv2.fisheye.undistortImage(img, KM, fd, Knew=KM),
        lambda t: cv2.fisheye.initUndistortRectifyMap(KM, fd, np.eye(3), KM, (W, H), t),
    )
    fisheye["params"] = {"k1": 0.08, "k2": -0.02, "k3": 0.004, "k4": -0.001}
    golden["image"]["cases"] = [opencv, fisheye]
    golden["opencv_version"] = cv2.__version__
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "undistort_golden.json")
    with open(path, "w") as f:
        json.dump(golden, f, separators=(",", ":"), allow_nan=False)
        f.write("\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
