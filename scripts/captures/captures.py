#!/usr/bin/env python3
"""Helpers of scripts/captures/lay-out.sh: turn fetched public captures into layouts vidloc reads.

  captures.py transforms SRC_DIR OUT NAME CHUNK TEST_EVERY [--portrait]
      A nerfstudio transforms.json capture whose images sit in SRC_DIR (next to or under the
      JSON file, looked up by base name) -> OUT/transforms.json + OUT/NAME/<frame>.png +
      OUT/split.txt ("chunk CHUNK", "test_every TEST_EVERY"). Intrinsics are rescaled from the
      JSON's w x h to the images' size (longer side at most 640 px, images downscaled if larger);
      the distortion coefficients (k1 k2 p1 p2, camera_model) are kept. With --portrait every
      image is rotated 90 degrees clockwise and intrinsics, distortion and poses follow (see
      rotate_cw below).

  captures.py sevenscenes SRC_DATA OUT_SEQ FIRST COUNT
      7-Scenes frames (frame-NNNNNN.color.jpg / .depth.png / .pose.txt, 585/320/240 camera) ->
      a TUM RGB-D sequence directory OUT_SEQ (rgb/, depth/ at 5000 units per metre, rgb.txt,
      depth.txt, groundtruth.txt at a nominal 30 Hz, camera.txt), frames FIRST..FIRST+COUNT-1.
      scripts/tum-chunks.py then cuts it into chunks.

  captures.py kitti SEQ_DIR OUT NAME CHUNK TEST_EVERY
      A KITTI odometry excerpt (calib.txt with P0, poses.txt with one 3x4 camera-to-world row per
      frame, image_l/NNNNNN.png) -> a COLMAP text model OUT/sparse/0/{cameras,images}.txt
      (PINHOLE: KITTI's images are rectified; world-to-camera quaternions) and
      OUT/images/NAME/NNNNNN.png downscaled to a longer side of 640 px, + OUT/split.txt.

  captures.py kitti_odometry IMAGE_DIR POSES CALIB OUT NAME CHUNK TEST_EVERY
      Consecutive frames of a KITTI odometry sequence as the benchmark ships them (IMAGE_DIR =
      its image_0/, NNNNNN.png named by frame number; POSES = its poses/XX.txt for the whole
      sequence, row i = frame i, camera-to-world of cam0; CALIB = its calib.txt with P0) -> the
      same COLMAP text layout as `kitti` (PINHOLE from P0, world-to-camera quaternions, images
      downscaled to a longer side of 640 px, split.txt with `scale 1`). The frames present must
      be consecutive; each takes the pose row of its own frame number.

  captures.py sevenscenes_phone SRC_DATA OUT NAME FIRST COUNT CHUNK TEST_EVERY [--tall] [--lens K1,K2,P1,P2]
      7-Scenes frames FIRST..FIRST+COUNT-1 as a transforms.json capture (poses turned to
      nerfstudio's OpenGL axes, 585/320/240 camera, RGB only) -> OUT/transforms.json +
      OUT/NAME/<frame>.png + OUT/split.txt. --tall keeps the centre 9:16 of each frame
      (270x480: upright content in a portrait frame, as a phone held upright records). --lens
      passes each frame through an OpenCV lens with those coefficients (camera_model OPENCV:
      every output pixel takes the source pixel cv2.undistortPoints would map it to, bilinear),
      so the capture's images are distorted as its transforms.json says and vidloc must undo it.

Deterministic: same inputs, same bytes (PNG written by Pillow without timestamps).
"""
import json
import math
import os
import shutil
import sys

import numpy as np
from PIL import Image

MAX_SIDE = 640


# ---------------------------------------------------------------------------------------------
# transforms.json captures


def write_split(out, n, chunk, test_every, what, metres=None):
    """Writes OUT/split.txt: chunks of CHUNK consecutive frames, every TEST_EVERY-th chunk test;
    `what` describes the frames, `metres` (a sentence) says why the poses are metric (then the
    file says `scale 1`). Returns the length of the last chunk."""
    last = n - (math.ceil(n / chunk) - 1) * chunk
    note = f"; {metres}" if metres else ""
    with open(os.path.join(out, "split.txt"), "w") as f:
        f.write(f"# {n} frames of {what}: chunks of {chunk} consecutive frames (the last one {last}), "
                f"every {test_every}-th chunk is test{note}\n"
                f"chunk {chunk}\ntest_every {test_every}\n" + ("scale 1\n" if metres else ""))
    return last


def rotate_cw(k, w, h, dist, c2w_gl):
    """The same shot with the image rotated 90 degrees clockwise (a roll of the camera about its
    optical axis). Pixel (u, v) of the w x h image goes to (h - v, u) of the h x w image, so in
    OpenCV camera axes x' = -y, y' = x, z' = z:
      fx' = fy, fy' = fx, cx' = h - cy, cy' = cx;
      radial k1 k2 (k3) unchanged, tangential p1' = p2, p2' = -p1;
      c2w_cv' = c2w_cv . M with M = [[0,1,0],[-1,0,0],[0,0,1]] (columns: the new axes in the old
      camera frame), which in OpenGL axes (diag(1,-1,-1) on both sides) is
      c2w_gl' = c2w_gl . [[0,-1,0],[1,0,0],[0,0,1]]: the new right is the old up, the new up the
      old left."""
    fx, fy, cx, cy = k
    k2 = (fy, fx, h - cy, cx)
    d2 = dict(dist)
    p1, p2 = dist.get("p1", 0.0), dist.get("p2", 0.0)
    if "p1" in dist or "p2" in dist:
        d2["p1"], d2["p2"] = p2, (-p1 if p1 != 0.0 else 0.0)
    r = np.eye(4)
    r[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    return k2, h, w, d2, c2w_gl @ r


def find_image(src, file_path):
    for cand in (os.path.join(src, file_path), os.path.join(src, os.path.basename(file_path))):
        if os.path.isfile(cand):
            return cand
    raise SystemExit(f"image {file_path} not found under {src}")


def transforms(src, out, name, chunk, test_every, portrait, tall=False):
    """`portrait`: every image rotated 90 degrees clockwise (the content lies on its side, as in a
    phone file whose rotation flag was ignored). `tall`: the centre 9:16 of every image, cut
    before downscaling (upright content in a portrait frame, as a phone held upright records)."""
    with open(os.path.join(src, "transforms.json")) as f:
        t = json.load(f)
    frames = sorted(t["frames"], key=lambda fr: fr["file_path"])
    first = Image.open(find_image(src, frames[0]["file_path"]))
    iw, ih = first.size
    if abs(iw / float(t["w"]) - ih / float(t["h"])) > 1e-3:
        raise SystemExit(f"aspect ratio of the images {iw}x{ih} differs from the JSON's {t['w']}x{t['h']}")
    # The source box kept (all of it, or the centre 9:16 for `tall`), in image pixels.
    bw = round(ih * 9 / 16) if tall else iw
    box = ((iw - bw) // 2, 0, (iw - bw) // 2 + bw, ih)
    scale_img = min(1.0, MAX_SIDE / max(bw, ih))
    ow, oh = round(bw * scale_img), round(ih * scale_img)
    s_json = iw / float(t["w"])  # JSON pixels -> image pixels
    sx, sy = ow / float(bw), oh / float(ih)
    k = (t["fl_x"] * s_json * sx, t["fl_y"] * s_json * sy,
         (t["cx"] * s_json - box[0]) * sx, t["cy"] * s_json * sy)
    w, h = ow, oh
    dist = {key: t[key] for key in ("k1", "k2", "k3", "k4", "p1", "p2") if key in t}
    if portrait:
        k, w, h, dist, _ = rotate_cw(k, w, h, dist, np.eye(4))
    if os.path.isdir(out):
        shutil.rmtree(out)
    os.makedirs(os.path.join(out, name))
    out_frames = []
    for fr in frames:
        base = os.path.splitext(os.path.basename(fr["file_path"]))[0] + ".png"
        img = Image.open(find_image(src, fr["file_path"])).convert("RGB")
        if img.size != (iw, ih):
            raise SystemExit(f"{fr['file_path']}: {img.size}, expected {(iw, ih)}")
        if box != (0, 0, iw, ih):
            img = img.crop(box)
        if (ow, oh) != img.size:
            img = img.resize((ow, oh), Image.LANCZOS)
        m = np.array(fr["transform_matrix"], dtype=float)
        if m.shape == (3, 4):
            m = np.vstack([m, [0, 0, 0, 1]])
        if portrait:
            img = img.transpose(Image.Transpose.ROTATE_270)  # 90 degrees clockwise
            m = rotate_cw((0, 0, 0, 0), 1, 1, {}, m)[4]
        img.save(os.path.join(out, name, base), optimize=False)
        out_frames.append({"file_path": f"{name}/{base}",
                           "transform_matrix": [[round(float(v), 12) for v in row] for row in m]})
    doc = {"camera_model": t.get("camera_model", "OPENCV"),
           "fl_x": k[0], "fl_y": k[1], "cx": k[2], "cy": k[3], "w": w, "h": h}
    doc.update(dist)
    doc["frames"] = out_frames
    with open(os.path.join(out, "transforms.json"), "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    n = len(out_frames)
    last = write_split(out, n, chunk, test_every, "one video")
    print(f"{out}: {n} frames {w}x{h}, fx {k[0]:.2f} fy {k[1]:.2f} cx {k[2]:.2f} cy {k[3]:.2f}, "
          f"distortion {dist}, chunks of {chunk}, last {last}")


# ---------------------------------------------------------------------------------------------
# 7-Scenes frames -> TUM sequence


def mat_to_quat_xyzw(r):
    """Rotation matrix -> unit quaternion (x, y, z, w), w >= 0."""
    t = np.trace(r)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        w, x, y, z = 0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        w, x, y, z = (r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        w, x, y, z = (r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
        w, x, y, z = (r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s
    q = np.array([x, y, z, w])
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def sevenscenes(src, out, first, count):
    t0, hz = 1000.0, 30.0
    if os.path.isdir(out):
        shutil.rmtree(out)
    os.makedirs(os.path.join(out, "rgb"))
    os.makedirs(os.path.join(out, "depth"))
    rgb, depth, gt = [], [], []
    for i in range(first, first + count):
        stem = os.path.join(src, f"frame-{i:06d}")
        ts = f"{t0 + (i - first) / hz:.6f}"
        shutil.copyfile(stem + ".color.jpg", os.path.join(out, "rgb", f"{ts}.jpg"))
        d = np.array(Image.open(stem + ".depth.png")).astype(np.int64)  # millimetres, 65535 = none
        d = np.where((d == 0) | (d == 65535) | (d * 5 > 65535), 0, d * 5).astype(np.uint16)
        Image.fromarray(d).save(os.path.join(out, "depth", f"{ts}.png"))
        m = np.loadtxt(stem + ".pose.txt")  # camera-to-world
        q = mat_to_quat_xyzw(m[:3, :3])
        rgb.append(f"{ts} rgb/{ts}.jpg\n")
        depth.append(f"{ts} depth/{ts}.png\n")
        gt.append(f"{ts} " + " ".join(f"{v:.7f}" for v in (*m[:3, 3], *q)) + "\n")
    src_note = f"# 7-Scenes frames {first}..{first + count - 1} of {src}, nominal 30 Hz timestamps\n"
    for fname, lines, header in [("rgb.txt", rgb, "# timestamp filename\n"),
                                 ("depth.txt", depth, "# timestamp filename (5000 units per metre; 0 = none)\n"),
                                 ("groundtruth.txt", gt, "# timestamp tx ty tz qx qy qz qw (camera-to-world)\n")]:
        with open(os.path.join(out, fname), "w") as f:
            f.write(src_note + header)
            f.writelines(lines)
    with open(os.path.join(out, "camera.txt"), "w") as f:
        f.write("# 7-Scenes Kinect camera (dataset documentation; depth not registered to colour)\n")
        f.write("585 585 320 240 640 480\n")
    print(f"{out}: {count} frames")


# ---------------------------------------------------------------------------------------------
# KITTI odometry excerpt -> COLMAP text model


def colmap_image_line(i, c2w, name):
    """One image of a COLMAP images.txt (and its empty POINTS2D line) from a 3x4 camera-to-world
    matrix in OpenCV camera axes: COLMAP stores world-to-camera as qw qx qy qz tx ty tz."""
    r, t = c2w[:, :3], c2w[:, 3]
    rw = r.T  # world-to-camera
    tw = -rw @ t
    q = mat_to_quat_xyzw(rw)
    return (f"{i} {q[3]:.10f} {q[0]:.10f} {q[1]:.10f} {q[2]:.10f} "
            f"{tw[0]:.8f} {tw[1]:.8f} {tw[2]:.8f} 1 {name}\n\n")


def write_colmap_pinhole(out, camera, lines, note):
    """OUT/sparse/0/cameras.txt (one PINHOLE camera: w, h, fx, fy, cx, cy) and images.txt (its
    header, then `note` as a comment line, then `lines`)."""
    w, h, fx, fy, cx, cy = camera
    with open(os.path.join(out, "sparse", "0", "cameras.txt"), "w") as f:
        f.write("# Camera list with one line of data per camera:\n"
                "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n# Number of cameras: 1\n")
        f.write(f"1 PINHOLE {w} {h} {fx:.6f} {fy:.6f} {cx:.6f} {cy:.6f}\n")
    with open(os.path.join(out, "sparse", "0", "images.txt"), "w") as f:
        f.write("# Image list with two lines of data per image:\n"
                "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
                "#   POINTS2D[] as (X, Y, POINT3D_ID)\n" + note)
        f.writelines(lines)


def kitti(seq, out, name, chunk, test_every):
    calib = {}
    with open(os.path.join(seq, "calib.txt")) as f:
        for line in f:
            if ":" in line:
                key, vals = line.split(":", 1)
                calib[key.strip()] = np.array(vals.split(), dtype=float)
    if "P0" in calib:
        p0 = calib["P0"].reshape(3, 4)
    else:  # a calib.txt of bare rows: the first is P0
        with open(os.path.join(seq, "calib.txt")) as f:
            p0 = np.array(f.readline().split(), dtype=float).reshape(3, 4)
    poses = np.loadtxt(os.path.join(seq, "poses.txt")).reshape(-1, 3, 4)
    names = sorted(n for n in os.listdir(os.path.join(seq, "image_l")) if n.endswith(".png"))
    if len(names) != len(poses):
        raise SystemExit(f"{len(names)} images but {len(poses)} poses")
    iw, ih = Image.open(os.path.join(seq, "image_l", names[0])).size
    s = min(1.0, MAX_SIDE / max(iw, ih))
    w, h = round(iw * s), round(ih * s)
    sx, sy = w / iw, h / ih
    fx, fy, cx, cy = p0[0, 0] * sx, p0[1, 1] * sy, p0[0, 2] * sx, p0[1, 2] * sy
    if os.path.isdir(out):
        shutil.rmtree(out)
    os.makedirs(os.path.join(out, "sparse", "0"))
    os.makedirs(os.path.join(out, "images", name))
    lines = []
    for i, (n, m) in enumerate(zip(names, poses), start=1):
        img = Image.open(os.path.join(seq, "image_l", n)).convert("RGB").resize((w, h), Image.LANCZOS)
        img.save(os.path.join(out, "images", name, n))
        lines.append(colmap_image_line(i, m, f"{name}/{n}"))
    write_colmap_pinhole(out, (w, h, fx, fy, cx, cy), lines,
                         f"# Number of images: {len(lines)}, poses: KITTI odometry ground truth (GPS/INS)\n")
    n = len(lines)
    last = write_split(out, n, chunk, test_every, "one drive", "KITTI's ground truth is in metres")
    print(f"{out}: {n} frames {w}x{h}, fx {fx:.2f} fy {fy:.2f} cx {cx:.2f} cy {cy:.2f}, chunks of {chunk}, last {last}")


def kitti_odometry(image_dir, poses_file, calib_file, out, name, chunk, test_every):
    p0 = None
    with open(calib_file) as f:
        for line in f:
            if line.startswith("P0:"):
                p0 = np.array(line.split(":", 1)[1].split(), dtype=float).reshape(3, 4)
    if p0 is None:
        raise SystemExit(f"{calib_file}: no P0 line")
    all_poses = np.loadtxt(poses_file).reshape(-1, 3, 4)
    names = sorted(n for n in os.listdir(image_dir) if n.endswith(".png"))
    frames = [int(os.path.splitext(n)[0]) for n in names]
    if not names or frames != list(range(frames[0], frames[0] + len(frames))):
        raise SystemExit(f"{image_dir}: frames are not consecutive ({len(names)} files)")
    if frames[-1] >= len(all_poses):
        raise SystemExit(f"frame {frames[-1]} but only {len(all_poses)} pose rows in {poses_file}")
    iw, ih = Image.open(os.path.join(image_dir, names[0])).size
    s = min(1.0, MAX_SIDE / max(iw, ih))
    w, h = round(iw * s), round(ih * s)
    sx, sy = w / iw, h / ih
    fx, fy, cx, cy = p0[0, 0] * sx, p0[1, 1] * sy, p0[0, 2] * sx, p0[1, 2] * sy
    if os.path.isdir(out):
        shutil.rmtree(out)
    os.makedirs(os.path.join(out, "sparse", "0"))
    os.makedirs(os.path.join(out, "images", name))
    lines = []
    for i, (n, fr) in enumerate(zip(names, frames), start=1):
        img = Image.open(os.path.join(image_dir, n))
        if img.size != (iw, ih):
            raise SystemExit(f"{n}: {img.size}, expected {(iw, ih)}")
        img.convert("RGB").resize((w, h), Image.LANCZOS).save(os.path.join(out, "images", name, n))
        m = all_poses[fr]
        lines.append(colmap_image_line(i, m, f"{name}/{n}"))
    write_colmap_pinhole(out, (w, h, fx, fy, cx, cy), lines,
                         f"# Number of images: {len(lines)}, frames {frames[0]}..{frames[-1]}, "
                         "poses: KITTI odometry ground truth (GPS/INS)\n")
    n = len(lines)
    last = write_split(out, n, chunk, test_every, f"one drive (KITTI frames {frames[0]}..{frames[-1]})",
                       "KITTI's ground truth is in metres")
    print(f"{out}: {n} frames {w}x{h}, fx {fx:.2f} fy {fy:.2f} cx {cx:.2f} cy {cy:.2f}, chunks of {chunk}, last {last}")


# ---------------------------------------------------------------------------------------------
# 7-Scenes frames -> phone-style transforms.json capture (portrait crop, lens distortion)


def undistort_normalised(xd, yd, k1, k2, p1, p2, iterations=30):
    """Normalised distorted coordinates -> undistorted ones, the fixed-point iteration of OpenCV's
    cvUndistortPoints (OPENCV model: radial k1 k2, tangential p1 p2)."""
    x, y = xd.copy(), yd.copy()
    for _ in range(iterations):
        r2 = x * x + y * y
        radial = 1.0 + k1 * r2 + k2 * r2 * r2
        dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
        dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
        x, y = (xd - dx) / radial, (yd - dy) / radial
    return x, y


def distort_image(img, fx, fy, cx, cy, coeffs):
    """The image a lens with `coeffs` (k1 k2 p1 p2) and the same pinhole K would have recorded:
    output pixel (u, v) is sampled (bilinear) at the ideal pixel it images; outside -> black."""
    a = np.asarray(img, dtype=np.float64)
    h, w = a.shape[:2]
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    x, y = undistort_normalised((u - cx) / fx, (v - cy) / fy, *coeffs)
    su, sv = x * fx + cx, y * fy + cy
    u0, v0 = np.floor(su).astype(int), np.floor(sv).astype(int)
    fu, fv = (su - u0)[..., None], (sv - v0)[..., None]
    inside = ((u0 >= 0) & (v0 >= 0) & (u0 + 1 < w) & (v0 + 1 < h))[..., None]
    u0c, v0c = np.clip(u0, 0, w - 2), np.clip(v0, 0, h - 2)
    out = (a[v0c, u0c] * (1 - fu) * (1 - fv) + a[v0c, u0c + 1] * fu * (1 - fv)
           + a[v0c + 1, u0c] * (1 - fu) * fv + a[v0c + 1, u0c + 1] * fu * fv)
    out = np.where(inside, out, 0.0)
    return Image.fromarray(np.clip(np.rint(out), 0, 255).astype(np.uint8))


def sevenscenes_phone(src, out, name, first, count, chunk, test_every, tall, lens):
    fx = fy = 585.0
    cx, cy, w, h = 320.0, 240.0, 640, 480
    box = (0, 0, w, h)
    if tall:
        bw = round(h * 9 / 16)  # 270
        box = ((w - bw) // 2, 0, (w - bw) // 2 + bw, h)
        cx, w = cx - box[0], bw
    if os.path.isdir(out):
        shutil.rmtree(out)
    os.makedirs(os.path.join(out, name))
    gl = np.diag([1.0, -1.0, -1.0, 1.0])  # OpenCV camera axes <-> OpenGL's (y, z flipped)
    frames = []
    for i in range(first, first + count):
        stem = os.path.join(src, f"frame-{i:06d}")
        img = Image.open(stem + ".color.jpg").convert("RGB")
        if img.size != (640, 480):
            raise SystemExit(f"{stem}.color.jpg: {img.size}, expected (640, 480)")
        if tall:
            img = img.crop(box)
        if lens is not None:
            img = distort_image(img, fx, fy, cx, cy, lens)
        base = f"frame_{i - first + 1:05d}.png"
        img.save(os.path.join(out, name, base), optimize=False)
        m = np.loadtxt(stem + ".pose.txt") @ gl  # camera-to-world, OpenCV -> OpenGL camera axes
        frames.append({"file_path": f"{name}/{base}",
                       "transform_matrix": [[round(float(v), 12) for v in row] for row in m]})
    doc = {"camera_model": "OPENCV" if lens is not None else "PINHOLE",
           "fl_x": fx, "fl_y": fy, "cx": cx, "cy": cy, "w": w, "h": h}
    if lens is not None:
        doc.update(dict(zip(("k1", "k2", "p1", "p2"), lens)))
    doc["frames"] = frames
    with open(os.path.join(out, "transforms.json"), "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    n = len(frames)
    last = write_split(out, n, chunk, test_every, f"7-Scenes redkitchen (frames {first}..{first + count - 1}, 30 Hz)",
                       "7-Scenes poses are in metres")
    print(f"{out}: {n} frames {w}x{h}, fx {fx:.2f} cx {cx:.2f} cy {cy:.2f}, lens {lens}, chunks of {chunk}, last {last}")


def main():
    a = sys.argv[1:]
    if a and a[0] == "transforms" and len(a) in (6, 7):
        transforms(a[1], a[2], a[3], int(a[4]), int(a[5]), len(a) == 7 and a[6] == "--portrait",
                   len(a) == 7 and a[6] == "--tall")
    elif a and a[0] == "kitti" and len(a) == 6:
        kitti(a[1], a[2], a[3], int(a[4]), int(a[5]))
    elif a and a[0] == "kitti_odometry" and len(a) == 8:
        kitti_odometry(a[1], a[2], a[3], a[4], a[5], int(a[6]), int(a[7]))
    elif a and a[0] == "sevenscenes_phone" and len(a) >= 8:
        rest, tall, lens = a[8:], False, None
        while rest:
            if rest[0] == "--tall":
                tall, rest = True, rest[1:]
            elif rest[0] == "--lens" and len(rest) >= 2:
                lens, rest = tuple(float(v) for v in rest[1].split(",")), rest[2:]
                if len(lens) != 4:
                    raise SystemExit("--lens takes K1,K2,P1,P2")
            else:
                raise SystemExit(__doc__)
        sevenscenes_phone(a[1], a[2], a[3], int(a[4]), int(a[5]), int(a[6]), int(a[7]), tall, lens)
    elif a and a[0] == "sevenscenes" and len(a) == 5:
        sevenscenes(a[1], a[2], int(a[3]), int(a[4]))
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main()
